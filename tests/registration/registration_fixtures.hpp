#pragma once
// Shared inputs of the registration tests: the LM-O models and camera, and an LM-O model rendered
// by our renderer at a known pose in front of a wall with Kinect noise (as tests/refine does).
#include "lmo_scenes.hpp"

namespace pose6d::test {

// The model at T_cam_obj before the wall, LM-O's Kinect with its noise (seeded).
inline DepthImage rendered_kinect(const model::ObjectModel& m, const Eigen::Isometry3d& T_cam_obj, std::uint64_t seed) {
  return rendered_depth(m, T_cam_obj, synth::SensorKind::kinect, seed);
}

}  // namespace pose6d::test
