#include "pose6d/learn/refine_pose.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/geometry/kdtree.hpp"
#include "pose6d/geometry/normals.hpp"
#include "pose6d/model/surface_sampling.hpp"

namespace pose6d::learn {
namespace {

using synth::PrimitiveKind;
constexpr double kCm = 0.01;

PrimitiveKind kind_of(int label, const char* who) {
  if (label < 0 || label >= static_cast<int>(synth::kPrimitiveKinds.size())) {
    throw InvalidArgument(std::string(who) + ": class label " + std::to_string(label) + " is not one of the " +
                          std::to_string(synth::kPrimitiveKinds.size()) + " primitive classes (0.." +
                          std::to_string(synth::kPrimitiveKinds.size() - 1) + ")");
  }
  return synth::kPrimitiveKinds[static_cast<std::size_t>(label)];
}

// The size hypotheses a class starts from: Table C.1's middle for a single part (the size rounds
// measure it afterwards), every row for a combination (its sizes are fixed by the row).
std::vector<synth::PrimitiveShape> start_shapes(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::cube: return {synth::make_cube(7.5 * kCm)};
    case PrimitiveKind::cuboid: return {synth::make_cuboid(4 * kCm, 8 * kCm, 6 * kCm)};
    case PrimitiveKind::cylinder: return {synth::make_cylinder(3 * kCm, 6 * kCm)};
    case PrimitiveKind::i_beam: return {synth::make_i_beam(9 * kCm, 9 * kCm, 9 * kCm, 2 * kCm, 2 * kCm)};
    default: return synth::combination_rows(kind);  // Table C.1's fixed rows
  }
}

bool single_part(PrimitiveKind kind) {
  return kind == PrimitiveKind::cube || kind == PrimitiveKind::cuboid || kind == PrimitiveKind::cylinder ||
         kind == PrimitiveKind::i_beam;
}

double clamp_cm(double metres, double lo_cm, double hi_cm) { return std::clamp(metres, lo_cm * kCm, hi_cm * kCm); }

// The q-quantile of v (v is reordered).
double quantile(std::vector<double>& v, double q) {
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The observed points as the fits use them.
struct Observed {
  std::vector<Eigen::Vector3d> points;  // camera frame
  PointCloud cloud;                     // the same, camera frame (model_to_scene's scene)
  std::unique_ptr<geometry::KdTree> tree;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  PointCloud centred;  // points - centroid with PCA normals (scene_to_model's "model"), finite normals only
};

// A single part's size from the observed points in the object frame of T_cam_obj: along each axis
// the 2-98 % quantile span of the points. An axis counts as seen whole when a face along it is
// seen (at least 5 % of the points have a normal within 25 degrees of another axis: such a face
// spans the part's whole extent along this one); its size is then the span, clamped to Table
// C.1's range. An axis not seen whole (a part seen from straight above hides its height) is at
// least the span long, and the middle of what remains of the range, (max(span, lo) + hi) / 2,
// is the size with the smallest worst-case error.
synth::PrimitiveShape measured_shape(PrimitiveKind kind, const Observed& obs, const Eigen::Isometry3d& T_cam_obj,
                                     const synth::PrimitiveShape& current) {
  const Eigen::Isometry3d T_obj_cam = T_cam_obj.inverse();
  std::vector<double> axis[3];
  for (const Eigen::Vector3d& q : obs.points) {
    const Eigen::Vector3d p = T_obj_cam * q;
    for (int a = 0; a < 3; ++a) axis[a].push_back(p[a]);
  }
  Eigen::Vector3d span;
  for (int a = 0; a < 3; ++a) span[a] = quantile(axis[a], 0.98) - quantile(axis[a], 0.02);
  // Points on a face whose normal is along each object axis.
  Eigen::Vector3i on_face = Eigen::Vector3i::Zero();
  const double along = std::cos(25.0 * M_PI / 180.0);
  const Eigen::Matrix3d R_obj_cam = T_obj_cam.linear();
  for (std::size_t i = 0; i < obs.centred.size(); ++i) {
    const Eigen::Vector3d n = R_obj_cam * Eigen::Vector3d(obs.centred.nx[i], obs.centred.ny[i], obs.centred.nz[i]);
    for (int a = 0; a < 3; ++a) on_face[a] += std::abs(n[a]) >= along ? 1 : 0;
  }
  const double enough = 0.05 * static_cast<double>(obs.centred.size());
  const auto seen_whole = [&](int a) {
    for (int b = 0; b < 3; ++b) {
      if (b != a && on_face[b] >= enough) return true;
    }
    return false;
  };
  // The size along axis a (a cylinder's radius: half the larger of the x and y spans).
  const auto size = [&](int a, double seen, double lo_cm, double hi_cm) {
    if (seen_whole(a)) return clamp_cm(seen, lo_cm, hi_cm);
    return 0.5 * (clamp_cm(seen, lo_cm, hi_cm) + hi_cm * kCm);
  };
  switch (kind) {
    case PrimitiveKind::cube: {
      double side = 0.0;
      for (int a = 0; a < 3; ++a) side = std::max(side, seen_whole(a) ? span[a] : 0.0);
      return synth::make_cube(side > 0.0 ? clamp_cm(side, 5, 10) : size(0, span.maxCoeff(), 5, 10));
    }
    case PrimitiveKind::cuboid:
      return synth::make_cuboid(size(0, span.x(), 3, 5), size(1, span.y(), 6, 10), size(2, span.z(), 4, 8));
    case PrimitiveKind::cylinder:
      return synth::make_cylinder(clamp_cm(0.5 * std::max(span.x(), span.y()), 2, 4), size(2, span.z(), 4, 8));
    case PrimitiveKind::i_beam:
      // The web and flanges are inside the box the extents see: Table C.1's middle (2 cm).
      return synth::make_i_beam(size(0, span.x(), 8, 10), size(1, span.y(), 8, 10), size(2, span.z(), 8, 10),
                                2 * kCm, 2 * kCm);
    default: return current;
  }
}

// A model for fitting: its surface samples with normals (model frame) and a tree over them.
struct FitModel {
  synth::PrimitiveShape shape;
  PointCloud surface;
  std::unique_ptr<geometry::KdTree> tree;
};

FitModel fit_model(const synth::PrimitiveShape& shape, int samples) {
  FitModel m;
  m.shape = shape;
  m.surface = model::sample_surface(synth::primitive_mesh(shape), static_cast<std::size_t>(samples), 1);
  m.tree = std::make_unique<geometry::KdTree>(m.surface);
  return m;
}

struct Fit {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  refine::IcpResult icp;
  double fit_fraction = 0.0, coverage = 0.0, score = 0.0;
};

void score(const Observed& obs, const FitModel& model, double d, Fit& fit) {
  const Eigen::Isometry3d T_obj_cam = fit.T.inverse();
  std::size_t fits = 0;
  for (const Eigen::Vector3d& q : obs.points) {
    const Eigen::Vector3f p = (T_obj_cam * q).cast<float>();
    const geometry::KdTree::Neighbour nb = model.tree->nearest(p);
    if (nb.distance > 2.0 * d) continue;
    const std::size_t i = nb.index;
    const Eigen::Vector3f s(model.surface.x[i], model.surface.y[i], model.surface.z[i]);
    const Eigen::Vector3f n(model.surface.nx[i], model.surface.ny[i], model.surface.nz[i]);
    if (std::abs(n.dot(p - s)) <= d) ++fits;
  }
  std::size_t facing = 0, covered = 0;
  for (std::size_t i = 0; i < model.surface.size(); ++i) {
    const Eigen::Vector3d s = fit.T * Eigen::Vector3d(model.surface.x[i], model.surface.y[i], model.surface.z[i]);
    const Eigen::Vector3d n = fit.T.linear() * Eigen::Vector3d(model.surface.nx[i], model.surface.ny[i], model.surface.nz[i]);
    if (n.dot(s) >= 0.0) continue;  // faces away from the camera
    ++facing;
    if (obs.tree->nearest(s.cast<float>()).distance <= 2.0 * d) ++covered;
  }
  fit.fit_fraction = static_cast<double>(fits) / static_cast<double>(obs.points.size());
  fit.coverage = facing > 0 ? static_cast<double>(covered) / static_cast<double>(facing) : 0.0;
  fit.score = fit.fit_fraction * fit.coverage;
}

Fit run_fit(const Observed& obs, const FitModel& model, const Eigen::Isometry3d& T_start, const PoseRefineParams& params) {
  Fit fit;
  if (params.association == IcpAssociation::model_to_scene) {
    fit.icp = refine::icp_kdtree(model.surface, obs.cloud, *obs.tree, T_start, params.icp);
    fit.T = fit.icp.T;
  }
  // scene_to_model, or model_to_scene's fallback when the model's paired points are one plane (its
  // exact normals make the system singular; the observed normals' noise does not).
  if (params.association == IcpAssociation::scene_to_model || fit.icp.status == refine::IcpStatus::degenerate) {
    // The roles swapped: the observed points (centred, so that the ICP's turn is about a point near
    // the object) move onto the model's surface; T' = T_obj_cam * Translation(centroid).
    refine::IcpParams icp = params.icp;
    icp.visible_only = false;
    icp.self_occlusion = false;
    const Eigen::Isometry3d T_init = T_start.inverse() * Eigen::Translation3d(obs.centroid);
    fit.icp = refine::icp_kdtree(obs.centred, model.surface, *model.tree, T_init, icp);
    fit.T = (fit.icp.T * Eigen::Translation3d(-obs.centroid)).inverse();
  }
  score(obs, model, params.inlier_distance_m, fit);
  return fit;
}

// The frame of the observed faces: a1 the normal direction most normals share (within 15 degrees,
// up to sign), a2 the one most share among those perpendicular to a1 (within 15 degrees of the
// plane), a3 = a1 x a2. A primitive's faces are planes on its axes (and a cylinder's cap on its
// axis), so one of the 24 rotations taking the object's axes onto +-a1, +-a2, +-a3 is near the
// truth. None when fewer than 10 normals are known.
std::vector<Eigen::Matrix3d> face_frame_rotations(const PointCloud& normals) {
  std::vector<Eigen::Vector3d> n;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    if (std::isfinite(normals.nx[i])) n.emplace_back(normals.nx[i], normals.ny[i], normals.nz[i]);
  }
  if (n.size() < 10) return {};
  const double near = std::cos(15.0 * M_PI / 180.0), flat = std::sin(15.0 * M_PI / 180.0);
  const std::size_t step = std::max<std::size_t>(1, n.size() / 150);  // candidates tried
  const auto most_shared = [&](const auto& admissible) {
    Eigen::Vector3d best = Eigen::Vector3d::Zero();
    std::size_t best_count = 0;
    for (std::size_t c = 0; c < n.size(); c += step) {
      if (!admissible(n[c])) continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      std::size_t count = 0;
      for (const Eigen::Vector3d& m : n) {
        const double d = m.dot(n[c]);
        if (std::abs(d) >= near && admissible(m)) {
          sum += d > 0 ? m : Eigen::Vector3d(-m);
          ++count;
        }
      }
      if (count > best_count) {
        best_count = count;
        best = sum.normalized();
      }
    }
    return best;
  };
  const Eigen::Vector3d a1 = most_shared([](const Eigen::Vector3d&) { return true; });
  Eigen::Vector3d a2 = most_shared([&](const Eigen::Vector3d& m) { return std::abs(m.dot(a1)) <= flat; });
  if (a2.isZero()) a2 = a1.unitOrthogonal();
  a2 = (a2 - a2.dot(a1) * a1).normalized();
  const Eigen::Vector3d a3 = a1.cross(a2);
  const Eigen::Matrix3d A = (Eigen::Matrix3d() << a1, a2, a3).finished();
  // Every signed permutation matrix P with det +1: R = A P maps the object's axes onto +-a_i.
  std::vector<Eigen::Matrix3d> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
      for (int col = 0; col < 3; ++col) P(p[col], col) = (signs >> col) & 1 ? -1.0 : 1.0;
      if (P.determinant() > 0) out.push_back(A * P);
    }
  }
  return out;
}

void check_rigid(const Eigen::Isometry3d& T, std::size_t k) {
  const Eigen::Matrix3d& R = T.linear();
  if (!T.matrix().allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0) {
    throw InvalidArgument("refine_primitive_pose: start " + std::to_string(k) + " is not a finite rigid transform");
  }
}

}  // namespace

const char* icp_association_name(IcpAssociation association) {
  switch (association) {
    case IcpAssociation::scene_to_model: return "scene_to_model";
    case IcpAssociation::model_to_scene: return "model_to_scene";
  }
  return "?";
}

void PoseRefineParams::validate() const {
  require_param(association == IcpAssociation::scene_to_model || association == IcpAssociation::model_to_scene,
                "PoseRefineParams.association", "scene_to_model or model_to_scene", static_cast<int>(association));
  icp.validate();
  coarse_icp.validate();
  require_param(std::isfinite(start_offset_deg) && start_offset_deg > 0.0 && start_offset_deg <= 90.0,
                "PoseRefineParams.start_offset_deg", "finite and in (0, 90]", start_offset_deg);
  require_param(start_offset_steps >= 0 && start_offset_steps <= 3, "PoseRefineParams.start_offset_steps", "in [0, 3]",
                start_offset_steps);
  require_param(finalists >= 1, "PoseRefineParams.finalists", ">= 1", finalists);
  require_param(size_rounds >= 0 && size_rounds <= 5, "PoseRefineParams.size_rounds", "in [0, 5]", size_rounds);
  require_param(min_points >= 6, "PoseRefineParams.min_points", ">= 6", min_points);
  require_param(max_points >= 30 && max_points >= min_points, "PoseRefineParams.max_points", ">= 30 and >= min_points",
                max_points);
  require_param(surface_points >= 100, "PoseRefineParams.surface_points", ">= 100", surface_points);
  require_param(std::isfinite(tie_score) && tie_score >= 0.0 && tie_score <= 1.0, "PoseRefineParams.tie_score",
                "finite and in [0, 1]", tie_score);
  require_param(std::isfinite(inlier_distance_m) && inlier_distance_m > 0.0 && inlier_distance_m <= 0.05,
                "PoseRefineParams.inlier_distance_m", "finite and in (0, 0.05]", inlier_distance_m);
}

bool primitive_psi_sign_defined(int label) {
  const PrimitiveKind kind = kind_of(label, "primitive_psi_sign_defined");
  return kind != PrimitiveKind::cylinder && kind != PrimitiveKind::two_cylinders;
}

synth::PrimitiveShape middle_shape(int label) { return start_shapes(kind_of(label, "middle_shape")).front(); }

std::vector<Eigen::Isometry3d> pointnet_starts(const Eigen::Isometry3d& T_cam_obj, const Eigen::Matrix3d& R_cam_world,
                                               bool sign_defined) {
  std::vector<Eigen::Isometry3d> starts{T_cam_obj};
  if (!sign_defined) return starts;
  EulerXYZ e = euler_xyz_from_rotation(R_cam_world.transpose() * T_cam_obj.linear());
  e.psi = -e.psi;
  Eigen::Isometry3d flipped = T_cam_obj;
  flipped.linear() = R_cam_world * rotation_from_euler_xyz(e);
  starts.push_back(flipped);
  return starts;
}

RefinedPose refine_primitive_pose(const PointCloud& observed, int label, const std::vector<Eigen::Isometry3d>& starts,
                                  const PoseRefineParams& params) {
  params.validate();
  const PrimitiveKind kind = kind_of(label, "refine_primitive_pose");
  if (starts.empty()) throw InvalidArgument("refine_primitive_pose: no start pose given");
  for (std::size_t k = 0; k < starts.size(); ++k) check_rigid(starts[k], k);

  // The observed points: every k-th valid one, at most max_points.
  const std::size_t valid = observed.count_valid();
  if (valid < static_cast<std::size_t>(params.min_points)) {
    throw InvalidArgument("refine_primitive_pose: the observed object has " + std::to_string(valid) +
                          " valid points, at least " + std::to_string(params.min_points) + " are needed");
  }
  const std::size_t stride = (valid + static_cast<std::size_t>(params.max_points) - 1) / static_cast<std::size_t>(params.max_points);
  Observed obs;
  for (std::size_t i = 0, v = 0; i < observed.size(); ++i) {
    if (!observed.valid(i)) continue;
    if (v++ % stride == 0) obs.points.emplace_back(observed.x[i], observed.y[i], observed.z[i]);
  }
  obs.cloud.resize(obs.points.size());
  for (std::size_t i = 0; i < obs.points.size(); ++i) {
    obs.cloud.x[i] = static_cast<float>(obs.points[i].x());
    obs.cloud.y[i] = static_cast<float>(obs.points[i].y());
    obs.cloud.z[i] = static_cast<float>(obs.points[i].z());
    obs.centroid += obs.points[i];
  }
  obs.centroid /= static_cast<double>(obs.points.size());
  obs.tree = std::make_unique<geometry::KdTree>(obs.cloud);
  // [PCANormals] facing the camera, on the observed points' own neighbours: the face frame's
  // rotations, and scene_to_model's point-to-plane residuals.
  PointCloud with_normals = obs.cloud;
  geometry::NormalParams np;
  np.k = 16;
  geometry::estimate_normals(with_normals, *obs.tree, np);
  for (std::size_t i = 0; i < with_normals.size(); ++i) {
    if (!std::isfinite(with_normals.nx[i])) continue;
    obs.centred.x.push_back(with_normals.x[i] - static_cast<float>(obs.centroid.x()));
    obs.centred.y.push_back(with_normals.y[i] - static_cast<float>(obs.centroid.y()));
    obs.centred.z.push_back(with_normals.z[i] - static_cast<float>(obs.centroid.z()));
    obs.centred.nx.push_back(with_normals.nx[i]);
    obs.centred.ny.push_back(with_normals.ny[i]);
    obs.centred.nz.push_back(with_normals.nz[i]);
  }
  obs.centred.width = static_cast<std::uint32_t>(obs.centred.x.size());

  // The hypotheses: every start turned by the grid of offsets about its own axes, then the face
  // frame's 24 rotations at the first start's position.
  struct Hypothesis {
    Eigen::Isometry3d T;
    int start = 0;  // the caller's start it came from; -1: the face frame
  };
  std::vector<Hypothesis> hypotheses;
  const double step = params.start_offset_deg * M_PI / 180.0;
  const int k = params.start_offset_steps;
  for (std::size_t si = 0; si < starts.size(); ++si) {
    for (int a = -k; a <= k; ++a) {
      for (int b = -k; b <= k; ++b) {
        for (int c = -k; c <= k; ++c) {
          Eigen::Isometry3d T = starts[si];
          T.linear() = T.linear() * (Eigen::AngleAxisd(a * step, Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(b * step, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(c * step, Eigen::Vector3d::UnitZ()))
                                        .toRotationMatrix();
          hypotheses.push_back({T, static_cast<int>(si)});
        }
      }
    }
  }
  if (params.face_starts) {
    for (const Eigen::Matrix3d& R : face_frame_rotations(with_normals)) {
      Eigen::Isometry3d T = starts.front();
      T.linear() = R;
      hypotheses.push_back({T, -1});
    }
  }

  // The first, coarse fit of every hypothesis at each of the class's start sizes.
  struct Candidate {
    Fit fit;
    std::size_t shape = 0;
    int start = 0;
  };
  std::vector<FitModel> shapes;
  for (const synth::PrimitiveShape& sh : start_shapes(kind)) shapes.push_back(fit_model(sh, params.surface_points));
  PoseRefineParams coarse = params;
  coarse.icp = params.coarse_icp;
  std::vector<Candidate> first;
  int fits = 0;
  for (const Hypothesis& h : hypotheses) {
    for (std::size_t m = 0; m < shapes.size(); ++m) {
      first.push_back({run_fit(obs, shapes[m], h.T, coarse), m, h.start});
      ++fits;
    }
  }
  const auto better = [](const Candidate& x, const Candidate& y) { return x.fit.score > y.fit.score; };
  std::stable_sort(first.begin(), first.end(), better);
  first.resize(std::min(first.size(), static_cast<std::size_t>(params.finalists)));

  // The finalists: the full fit, then the size rounds (single parts): measure the size in the
  // fitted frame, fit again. The best score over all of them wins.
  // Each finalist keeps its best-scoring round.
  struct Final {
    Candidate c;
    synth::PrimitiveShape shape;
  };
  std::vector<Final> finals;
  for (const Candidate& c : first) {
    synth::PrimitiveShape shape = shapes[c.shape].shape;
    Fit fit = run_fit(obs, shapes[c.shape], c.fit.T, params);
    ++fits;
    std::optional<Final> own;
    for (int r = 0;; ++r) {
      if (!own || fit.score > own->c.fit.score) own = Final{Candidate{fit, c.shape, c.start}, shape};
      if (r == params.size_rounds || !single_part(kind)) break;
      shape = measured_shape(kind, obs, fit.T, shape);
      const FitModel model = fit_model(shape, params.surface_points);
      fit = run_fit(obs, model, fit.T, params);
      ++fits;
    }
    finals.push_back(*own);
  }
  // The best score wins; fits within tie_score of it are told apart by the nearest rotation to the
  // caller's first start (a cuboid whose width and height nearly agree fits as well turned 90
  // degrees about its length: the geometry cannot tell, the networks' rotation may).
  double top = 0.0;
  for (const Final& f : finals) top = std::max(top, f.c.fit.score);
  const auto angle_to_first = [&](const Fit& f) {
    const Eigen::Matrix3d D = starts.front().linear().transpose() * f.T.linear();
    return std::acos(std::clamp((D.trace() - 1.0) / 2.0, -1.0, 1.0));
  };
  const Final* chosen = nullptr;
  for (const Final& f : finals) {
    if (f.c.fit.score < top - params.tie_score) continue;
    if (chosen == nullptr || angle_to_first(f.c.fit) < angle_to_first(chosen->c.fit)) chosen = &f;
  }
  const Candidate* best = &chosen->c;
  const synth::PrimitiveShape& best_shape = chosen->shape;

  RefinedPose out;
  out.T_cam_obj = best->fit.T;
  out.shape = best_shape;
  out.status = best->fit.icp.status;
  out.iterations = best->fit.icp.iterations;
  out.rms_m = best->fit.icp.rms_m;
  out.inlier_fraction = best->fit.icp.inlier_fraction;
  out.fit_fraction = best->fit.fit_fraction;
  out.coverage = best->fit.coverage;
  out.score = best->fit.score;
  out.start = best->start;
  out.fits = fits;
  return out;
}

}  // namespace pose6d::learn
