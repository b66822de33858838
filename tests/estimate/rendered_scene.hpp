#pragma once
// Scenes made of meshes placed in a world (z up, metres), rendered for a camera looking at a point,
// exactly or through a sensor model (synth/sensor.hpp): the frames the workspace, occlusion and
// container tests of the locator look at. The instance image says which piece each pixel shows.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/mesh.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/sensor.hpp"

namespace pose6d::test {

struct ScenePiece {
  TriangleMesh mesh;                                            // metres, model frame
  Eigen::Isometry3d T_world_obj = Eigen::Isometry3d::Identity();
};

// A camera at `eye` looking at `target` with its x axis level (OpenCV axes: x right, y down).
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

struct RenderedScene {
  DepthImage depth;     // the sensor's raw units (camera.depth_scale)
  LabelImage instance;  // 0 = nothing, k + 1 = pieces[k], synth::kPlaneInstanceId = the floor
  Image<float> exact_m; // the rendered depth before the sensor, metres (0 = nothing)
  ColorImage color;     // the shaded colour image (empty unless asked for)
};

// With `floor`, the plane z = 0 of the world is drawn too. With `colours` (one per piece), the colour
// image is made too: each piece's flat colour under the renderer's Lambert shading.
inline RenderedScene render_scene(const std::vector<ScenePiece>& pieces, const Eigen::Isometry3d& T_world_cam,
                                  const CameraIntrinsics& camera, synth::SensorKind sensor, std::uint64_t seed,
                                  bool floor, const std::vector<synth::Rgb>& colours = {}) {
  const bool shade = !colours.empty();
  std::vector<synth::RenderObject> objects;
  for (const ScenePiece& p : pieces) {
    synth::RenderObject r;
    r.mesh = &p.mesh;
    r.T_cam_obj = T_world_cam.inverse() * p.T_world_obj;
    r.closed = is_closed_outward(p.mesh);
    if (shade) r.color = colours.at(objects.size());
    objects.push_back(r);
  }
  std::optional<synth::SupportPlane> plane;
  if (floor) {
    synth::SupportPlane s;
    s.normal = T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();  // world z = 0: n . p + t_z = 0
    s.offset_m = T_world_cam.translation().z();
    plane = s;
  }
  synth::RenderParams rp;
  rp.shade = shade;
  synth::Renderer renderer(rp);
  synth::RenderedFrame frame;
  renderer.render(camera, objects, plane, frame);
  synth::SensorParams sp;
  sp.kind = sensor;
  synth::SensorSimulator simulator(sp);
  RenderedScene out;
  simulator.simulate(frame.depth, camera, seed, out.depth);
  out.instance = std::move(frame.instance);
  out.exact_m = std::move(frame.depth);
  if (shade) out.color = std::move(frame.color);
  return out;
}

// The pixels of the pieces listed, relabelled 1, 2, ... in that order (a caller's segmentation).
inline LabelImage labels_of(const LabelImage& instance, const std::vector<std::uint16_t>& pieces) {
  LabelImage labels(instance.width, instance.height, 1, 0);
  for (std::size_t i = 0; i < instance.data.size(); ++i) {
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      if (instance.data[i] == pieces[k]) labels.data[i] = static_cast<std::uint16_t>(k + 1);
    }
  }
  return labels;
}

}  // namespace pose6d::test
