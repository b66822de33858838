#pragma once
// The symmetries of an object model: as models_info.json declares them ([BOP] dataset format) and
// as the pose errors use them, discretised the way the BOP toolkit builds them for MSSD and MSPD
// (bop_toolkit_lib/misc.py, get_symmetry_transformations).
#include <Eigen/Geometry>
#include <vector>

#include "pose6d/io/bop.hpp"

namespace pose6d::model {

// The declared symmetries (model-frame transforms, metres; the identity is not listed).
struct Symmetries {
  std::vector<Eigen::Isometry3d> discrete;          // models_info symmetries_discrete, file order
  std::vector<io::ContinuousSymmetry> continuous;   // models_info symmetries_continuous

  bool empty() const { return discrete.empty() && continuous.empty(); }
};

// The symmetries a models_info.json entry declares.
Symmetries symmetries_of(const io::ModelInfo& info);

// The BOP toolkit's default max_sym_disc_step (scripts/eval_bop19_pose.py): the largest fraction
// of the diameter that the vertex farthest from a continuous symmetry axis may travel between two
// consecutive discretised rotations.
inline constexpr double kBopMaxSymmetryStep = 0.01;

// Model-frame transforms S such that the model posed at T_gt * S looks the same as at T_gt.
// As the toolkit builds them:
// - the discrete set is the identity followed by the discrete symmetries, in file order;
// - each continuous symmetry (axis a, offset o) is discretised into n = ceil(pi / max_step) rotations
//   (315 for the default 0.01) by angles k * 2 pi / n, k = 0 .. n - 1, about the unit axis a through
//   o: R_k = Rodrigues(a / |a|, angle), t_k = o - R_k o; the rotations of all continuous symmetries
//   are listed one after the other (not composed with each other);
// - the result is every discretised continuous rotation composed with every discrete one,
//   C * D (discrete outer loop, continuous inner), or the discrete set when there is no continuous
//   symmetry.
// The identity is always the first element. Metres.
// Throws InvalidArgument for max_step not finite and > 0, or a continuous axis of zero length.
std::vector<Eigen::Isometry3d> symmetry_transformations(const Symmetries& symmetries,
                                                        double max_step = kBopMaxSymmetryStep);
// The same for the symmetries of a models_info.json entry.
std::vector<Eigen::Isometry3d> symmetry_transformations(const io::ModelInfo& info,
                                                        double max_step = kBopMaxSymmetryStep);

}  // namespace pose6d::model
