#pragma once
// Synthetic organised clouds with per-pixel ground truth for the segment tests: boxes (rotated about
// the vertical) on a floor, ray-cast analytically through a pinhole camera, with optional Gaussian
// depth noise. World frame: z up, floor z = 0 (a square of floor_half_m around the origin).
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/plane.hpp"

namespace pose6d::test {

struct SceneBox {
  Eigen::Vector3d centre;  // of the box, world
  Eigen::Vector3d size;    // full extents along its own x, y, z
  double yaw = 0.0;        // about world z
};

struct SceneParams {
  int width = 640, height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  double distance_m = 0.9;          // camera centre to the target
  double pitch_rad = 0.8;           // elevation above the floor
  Eigen::Vector3d target{0, 0, 0.05};
  double floor_half_m = 0.6;
  double noise_m = 0.0;             // depth noise (standard deviation)
  std::uint32_t seed = 1;
};

struct Scene {
  PointCloud cloud;                 // organised, camera frame, NaN where nothing is hit
  std::vector<int> truth;           // per pixel: -1 nothing, 0 floor, k + 1 box k
  Eigen::Vector3d floor_normal_cam; // unit, towards the camera
  double floor_d = 0.0;             // n . p + d = 0 in the camera frame
};

inline Scene render(const std::vector<SceneBox>& boxes, const SceneParams& p = {}) {
  const Eigen::Vector3d C = p.target + p.distance_m * Eigen::Vector3d(0.0, -std::cos(p.pitch_rad), std::sin(p.pitch_rad));
  const Eigen::Vector3d f = (p.target - C).normalized();
  const Eigen::Vector3d right = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = f.cross(right);
  Eigen::Matrix3d R;  // world <- camera
  R.col(0) = right;
  R.col(1) = down;
  R.col(2) = f;
  Scene s;
  const std::size_t n = static_cast<std::size_t>(p.width) * p.height;
  s.cloud.x.assign(n, NAN);
  s.cloud.y.assign(n, NAN);
  s.cloud.z.assign(n, NAN);
  s.cloud.width = static_cast<std::uint32_t>(p.width);
  s.cloud.height = static_cast<std::uint32_t>(p.height);
  s.truth.assign(n, -1);
  std::mt19937 rng(p.seed);
  std::normal_distribution<double> noise(0.0, p.noise_m > 0 ? p.noise_m : 1.0);
  for (int v = 0; v < p.height; ++v) {
    for (int u = 0; u < p.width; ++u) {
      const Eigen::Vector3d dc((u - p.cx) / p.fx, (v - p.cy) / p.fy, 1.0);
      const Eigen::Vector3d dw = R * dc;
      double best = std::numeric_limits<double>::infinity();
      int label = -1;
      if (dw.z() < 0) {
        const double t = -C.z() / dw.z();
        const Eigen::Vector3d q = C + t * dw;
        if (std::fabs(q.x()) <= p.floor_half_m && std::fabs(q.y()) <= p.floor_half_m) {
          best = t;
          label = 0;
        }
      }
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        const SceneBox& box = boxes[b];
        const Eigen::Matrix3d Rb = Eigen::AngleAxisd(box.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        const Eigen::Vector3d o = Rb.transpose() * (C - box.centre), d = Rb.transpose() * dw;
        double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
        bool hit = true;
        for (int a = 0; a < 3 && hit; ++a) {
          const double h = box.size[a] / 2;
          if (std::fabs(d[a]) < 1e-12) {
            hit = std::fabs(o[a]) <= h;
            continue;
          }
          double ta = (-h - o[a]) / d[a], tb = (h - o[a]) / d[a];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
          hit = t0 <= t1;
        }
        if (hit && t0 > 0 && t0 < best) {
          best = t0;
          label = static_cast<int>(b) + 1;
        }
      }
      if (label < 0) continue;
      const double depth = best + (p.noise_m > 0 ? noise(rng) : 0.0);  // dc.z() == 1: t is the depth
      const std::size_t i = static_cast<std::size_t>(v) * p.width + u;
      s.cloud.x[i] = static_cast<float>(dc.x() * depth);
      s.cloud.y[i] = static_cast<float>(dc.y() * depth);
      s.cloud.z[i] = static_cast<float>(depth);
      s.truth[i] = label;
    }
  }
  // Floor plane in the camera frame: n_cam = R^T z, through C's foot.
  s.floor_normal_cam = R.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d origin_cam = R.transpose() * (Eigen::Vector3d::Zero() - C);
  s.floor_d = -s.floor_normal_cam.dot(origin_cam);
  if (s.floor_d < 0) {
    s.floor_normal_cam = -s.floor_normal_cam;
    s.floor_d = -s.floor_d;
  }
  return s;
}

// The points of the scene above its floor: remove_plane's `rest` with the known floor plane.
inline std::vector<std::uint32_t> above_floor(const Scene& s) {
  segment::Plane floor;
  floor.normal = s.floor_normal_cam.cast<float>();
  floor.d = static_cast<float>(s.floor_d);
  return segment::remove_plane(s.cloud, floor, segment::PlaneRemovalParams{}).rest;
}

// The occlusion merge's case: a long flat box (1 cm above the floor removal threshold) and a tall
// narrow box standing in front of its middle, so that DBSCAN sees the flat box as two parts.
inline Scene occluded_flat_box_scene() {
  SceneParams sp;
  sp.noise_m = 0.001;
  sp.pitch_rad = 0.5;
  return render({{Eigen::Vector3d(0, 0.08, 0.03), Eigen::Vector3d(0.4, 0.16, 0.06), 0.0},
                 {Eigen::Vector3d(0, -0.12, 0.15), Eigen::Vector3d(0.06, 0.06, 0.3), 0.0}},
                sp);
}

// The cloud without its invalid points (what a PCD writer that drops NaNs produces), and for each
// kept point its pixel.
inline PointCloud drop_invalid(const PointCloud& c, std::vector<std::uint32_t>* pixel_of = nullptr) {
  PointCloud out;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.valid(i)) continue;
    out.x.push_back(c.x[i]);
    out.y.push_back(c.y[i]);
    out.z.push_back(c.z[i]);
    if (pixel_of) pixel_of->push_back(static_cast<std::uint32_t>(i));
  }
  out.width = static_cast<std::uint32_t>(out.x.size());
  out.height = 1;
  return out;
}

// Intersection over union of two index sets (each ascending).
inline double iou(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  std::size_t i = 0, j = 0, inter = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] == b[j]) {
      ++inter;
      ++i;
      ++j;
    } else if (a[i] < b[j]) {
      ++i;
    } else {
      ++j;
    }
  }
  const std::size_t uni = a.size() + b.size() - inter;
  return uni ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
}

}  // namespace pose6d::test
