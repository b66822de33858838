// Acceptance of the foundation on real data: the LM-O Kinect frame deprojected with the LM-O camera
// agrees with the ground-truth-posed LM-O models. If deprojection, the camera reader, the PLY
// reader, the BOP readers or the pose convention were wrong, the models would miss the cloud by
// centimetres or more.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/geometry/kdtree.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/ply.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::geometry;
using pose6d::test::shared_data;

namespace {
std::string model_path(int obj_id) {
  char name[64];
  std::snprintf(name, sizeof name, "lmo/models/obj_%06d.ply", obj_id);
  return shared_data(name);
}
}  // namespace

TEST(LmoAlignment, GtPosedModelsLandOnTheDeprojectedDepth) {
  POSE6D_REQUIRE_DATA();
  const CameraIntrinsics camera = io::read_camera_json(shared_data("lmo/camera.json"));
  const DepthImage depth = io::read_depth(shared_data("lmo/test/000002/depth/000003.png"));
  const PointCloud cloud = depth_to_cloud(depth, camera);
  const std::size_t nonzero = static_cast<std::size_t>(std::count_if(depth.data.begin(), depth.data.end(), [](auto v) { return v != 0; }));
  ASSERT_EQ(cloud.count_valid(), nonzero);
  const KdTree tree(cloud);

  const auto gt = io::read_scene_gt(shared_data("lmo/test/000002/scene_gt.json")).at(3);
  const auto info = io::read_scene_gt_info(shared_data("lmo/test/000002/scene_gt_info.json")).at(3);
  ASSERT_EQ(gt.size(), info.size());

  int checked = 0;
  for (std::size_t k = 0; k < gt.size(); ++k) {
    if (info[k].visib_fract <= 0.5) continue;
    const TriangleMesh model = io::read_ply_mesh(model_path(gt[k].obj_id), 0.001);
    ASSERT_TRUE(model.has_normals());
    const Eigen::Isometry3f T = gt[k].T_cam_obj.cast<float>();
    std::vector<float> distances;
    for (std::size_t i = 0; i < model.vertices.size(); ++i) {
      // Visible vertices: facing the camera, inside the image, with a measurement at their pixel
      // that is not more than 20 mm in front of them (i.e. not hidden behind another object).
      const Eigen::Vector3f p = T * model.vertices[i];
      const Eigen::Vector3f n = T.linear() * model.normals[i];
      if (n.dot(p) >= 0.0f) continue;
      const Eigen::Vector2d uv = project(camera, p.cast<double>());
      const long u = std::lround(uv.x()), v = std::lround(uv.y());
      if (u < 0 || v < 0 || u >= depth.width || v >= depth.height) continue;
      const std::uint16_t measured = depth.at(static_cast<int>(u), static_cast<int>(v));
      if (measured == 0 || measured * 1e-3f < p.z() - 0.020f) continue;
      distances.push_back(tree.nearest(p).distance);
    }
    ASSERT_GT(distances.size(), 100u) << "obj " << gt[k].obj_id;
    std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
    const float median_mm = distances[distances.size() / 2] * 1000.0f;
    std::printf("obj %2d visib_fract %.3f: %zu visible vertices, median distance to the cloud %.2f mm\n", gt[k].obj_id,
                info[k].visib_fract, distances.size(), median_mm);
    EXPECT_LT(median_mm, 15.0f) << "obj " << gt[k].obj_id;
    ++checked;
  }
  EXPECT_GE(checked, 4);
}
