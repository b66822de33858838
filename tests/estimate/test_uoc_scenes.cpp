// The locator on real RealSense frames of rooms (../shared/data/uoc, counted by eye in its README):
// a large table (000000, 10 objects), a small table on a larger carpet floor (000005, 3 objects),
// a table with chairs and floor behind (000007, 5 objects). The support must be the table (a
// table-top pixel lies on the chosen plane) and the objects reported those on it, within
// max(2, 25 %) of the count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::shared_data;

namespace {

struct UocFrame {
  const char* name;
  int table_u, table_v;  // a pixel of the table top
  int objects;           // on the table, by eye
};

// 000005 and 000007: the pixels the data README names. 000000: (100, 430), the bare wood in the
// bottom-left corner between the can at the left edge (x 25-130, y 265-360) and the teal bowl
// (from x 165): the table fills the whole lower half of that frame and nothing else stands there.
const UocFrame kFrames[] = {{"000000", 100, 430, 10}, {"000005", 300, 300, 3}, {"000007", 300, 400, 5}};

}  // namespace

TEST(UocScenesSlow, TheSupportIsTheTableAndTheObjectsThoseOnIt) {
  POSE6D_REQUIRE_DATA();
  const CameraIntrinsics camera = io::read_camera_json(shared_data("uoc/camera_params.json"));
  estimate::PlaneLocator locator;
  for (const UocFrame& f : kFrames) {
    SCOPED_TRACE(f.name);
    const DepthImage depth = io::read_depth(shared_data(std::string("uoc/") + f.name + "-depth.png"));
    const estimate::LocateResult r = locator.locate(depth, camera);
    ASSERT_TRUE(r.ok()) << r.message;

    // The table pixel, deprojected here from the intrinsics, lies on the chosen plane.
    const std::uint16_t raw = depth.data[static_cast<std::size_t>(f.table_v) * depth.width + f.table_u];
    ASSERT_GT(raw, 0);
    const double z = raw * 1e-3;
    const Eigen::Vector3f p(static_cast<float>((f.table_u - camera.cx) / camera.fx * z),
                            static_cast<float>((f.table_v - camera.cy) / camera.fy * z), static_cast<float>(z));
    EXPECT_LT(std::abs(r.plane.signed_distance(p)), 0.01f);
    const std::uint32_t pixel = static_cast<std::uint32_t>(f.table_v * depth.width + f.table_u);
    EXPECT_TRUE(std::binary_search(r.plane_indices.begin(), r.plane_indices.end(), pixel));

    const double tolerance = std::max(2.0, 0.25 * f.objects);
    EXPECT_LE(std::abs(static_cast<double>(r.objects.size()) - f.objects), tolerance) << r.objects.size() << " objects";
  }
}

TEST(UocScenesSlow, LargestPicksTheFloorUnderTheSmallTable) {
  POSE6D_REQUIRE_DATA();
  // 000005: the floor is the largest plane; the table pixel is then not on the chosen plane.
  const CameraIntrinsics camera = io::read_camera_json(shared_data("uoc/camera_params.json"));
  estimate::LocateParams params;
  params.segment.workspace.choice = segment::PlaneChoice::largest;
  estimate::PlaneLocator locator(params);
  const DepthImage depth = io::read_depth(shared_data("uoc/000005-depth.png"));
  const estimate::LocateResult r = locator.locate(depth, camera);
  ASSERT_GE(r.planes.size(), 2u);
  EXPECT_EQ(r.support_index, 0u);
  const std::uint32_t pixel = 300 * 640 + 300;
  EXPECT_FALSE(std::binary_search(r.plane_indices.begin(), r.plane_indices.end(), pixel));
}
