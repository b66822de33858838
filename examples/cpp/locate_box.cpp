// Locates a box on a floor in a depth frame that it renders itself, and prints the pose against the
// ground truth: the smallest whole program on an installed pose6d (examples/cpp/CMakeLists.txt).
#include <cmath>
#include <cstdio>
#include <exception>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/estimator.hpp"
#include "pose6d/estimate/frame.hpp"
#include "pose6d/synth/box_scene.hpp"

int main() {
  try {
    // A 20 x 12 x 8 cm box turned 0.5 rad about the vertical, seen from 0.9 m (the defaults).
    const pose6d::synth::BoxScene scene = pose6d::synth::make_box_scene();

    pose6d::estimate::Frame frame;
    frame.depth = scene.depth;
    frame.camera = pose6d::CameraIntrinsics::realsense_d435();
    frame.T_world_cam = scene.T_world_cam;
    frame.name = "box scene";

    const auto estimator = pose6d::estimate::make_estimator("locate", {{"preset", "standard"}});
    const pose6d::estimate::EstimateResult result = estimator->estimate(frame);
    std::printf("locate: %s, %zu object(s)\n", pose6d::segment::to_string(result.reason), result.detections.size());
    if (result.detections.empty()) return 1;

    // The locator's box frame has its origin at the box centre; the scene's at its bottom face.
    const pose6d::estimate::Detection& box = result.detections.front();
    const Eigen::Vector3d centre = box.T_world_obj->translation();
    const Eigen::Vector3d truth = scene.T_world_box * Eigen::Vector3d(0, 0, 0.04);
    const Eigen::Vector3d e = box.extents_m;
    std::printf("box: %.3f x %.3f x %.3f m, centre in the world (%.4f, %.4f, %.4f) m\n", e.x(), e.y(), e.z(),
                centre.x(), centre.y(), centre.z());
    std::printf("centre error %.1f mm\n", (centre - truth).norm() * 1e3);
    return 0;
  } catch (const pose6d::Error& e) {
    std::fprintf(stderr, "locate_box: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locate_box: internal error: %s\n", e.what());
    return 2;
  }
}
