// pcl_locate: the plane locator's pipeline written with PCL 1.13, the peer bench/compare_locate.py runs
// beside pose6d and Open3D on the same frames.
//
//   depth -> cloud (valid pixels only, pinhole x = (u - cx) z / fx, y = (v - cy) z / fy)
//   SACSegmentation: SACMODEL_PLANE, SAC_RANSAC, 1000 iterations, 1 cm threshold (PCL's default
//     least-squares refit of the coefficients, whose inliers are then re-selected at 1 cm)
//   ExtractIndices (negative): drop the plane's inliers, i.e. the points within 1 cm of it
//   EuclideanClusterExtraction: tolerance 2 cm, min cluster size 10, search::KdTree
//   the largest cluster, its centroid (camera frame, metres)
//
// Usage: pcl_locate [--reps N] [--warmup W] DEPTH.png CAMERA.json [DEPTH.png CAMERA.json ...]
// CAMERA is a BOP camera.json or one scene_camera.json entry (read with pose6d's io, untimed, so
// that every program in the comparison sees the same pixels and intrinsics). Each frame runs
// W + N times; the timed part is the pipeline above from the decoded 16-bit image to the centroid.
// Prints one JSON object: the PCL version and, per frame, the median and every time (ms), the
// number of clusters, the largest one's size and centroid (null when there is no cluster).
#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/common/centroid.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/pcl_config.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"

namespace {

using pose6d::bench::median_or_nan;

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

struct Located {
  std::size_t clusters = 0, points = 0, plane_inliers = 0;
  bool found = false;  // a cluster was found; then centroid is its centre
  double centroid[3] = {0.0, 0.0, 0.0};
};

Cloud::Ptr depth_to_cloud(const pose6d::DepthImage& depth, const pose6d::CameraIntrinsics& cam) {
  auto cloud = Cloud::Ptr(new Cloud);
  cloud->reserve(depth.data.size());
  const float scale = static_cast<float>(cam.metres_per_unit());
  const float fx = static_cast<float>(cam.fx), fy = static_cast<float>(cam.fy);
  const float cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const std::uint16_t raw = depth.at(u, v);
      if (raw == 0) continue;
      const float z = static_cast<float>(raw) * scale;
      cloud->push_back(pcl::PointXYZ((static_cast<float>(u) - cx) * z / fx, (static_cast<float>(v) - cy) * z / fy, z));
    }
  }
  return cloud;
}

Located locate(const pose6d::DepthImage& depth, const pose6d::CameraIntrinsics& cam) {
  Located out;
  const Cloud::Ptr cloud = depth_to_cloud(depth, cam);
  if (cloud->size() < 3) return out;

  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setMaxIterations(1000);
  seg.setDistanceThreshold(0.01);
  seg.setInputCloud(cloud);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients coefficients;
  seg.segment(*inliers, coefficients);
  out.plane_inliers = inliers->indices.size();

  Cloud::Ptr rest(new Cloud);
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  extract.setInputCloud(cloud);
  extract.setIndices(inliers);
  extract.setNegative(true);
  extract.filter(*rest);
  if (rest->empty()) return out;

  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(rest);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(0.02);
  ec.setMinClusterSize(10);
  ec.setSearchMethod(tree);
  ec.setInputCloud(rest);
  ec.extract(clusters);
  out.clusters = clusters.size();
  if (clusters.empty()) return out;

  // PCL returns the clusters largest first; do not rely on it.
  const auto largest = std::max_element(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
    return a.indices.size() < b.indices.size();
  });
  Eigen::Vector4d centroid = Eigen::Vector4d::Zero();
  pcl::compute3DCentroid(*rest, largest->indices, centroid);
  out.points = largest->indices.size();
  out.found = true;
  for (int k = 0; k < 3; ++k) out.centroid[k] = centroid[k];
  return out;
}

int usage() {
  std::fprintf(stderr,
               "usage: pcl_locate [--reps N] [--warmup W] DEPTH.png CAMERA.json [DEPTH.png CAMERA.json ...]\n"
               "  the plane locator's pipeline in PCL %s; prints one JSON object (median ms, centroid per frame)\n",
               PCL_VERSION_PRETTY);
  return 2;
}

int parse_count(const char* text, const char* option, int minimum) {
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || value < minimum || value > 1000000) {
    std::fprintf(stderr, "pcl_locate: error: %s: '%s' is not an integer >= %d\n", option, text, minimum);
    std::exit(2);
  }
  return static_cast<int>(value);
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 10, warmup = 1;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--reps" || arg == "--warmup") && i + 1 < argc) {
      (arg == "--reps" ? reps : warmup) = parse_count(argv[i + 1], argv[i], arg == "--reps" ? 1 : 0);
      ++i;
    } else if (arg == "-h" || arg == "--help") {
      usage();
      return 0;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "pcl_locate: error: unknown option '%s'\n", arg.c_str());
      return usage();
    } else {
      paths.push_back(arg);
    }
  }
  if (paths.empty() || paths.size() % 2 != 0) return usage();

  try {
    nlohmann::json frames = nlohmann::json::array();
    for (std::size_t f = 0; f < paths.size(); f += 2) {
      const pose6d::DepthImage depth = pose6d::io::read_depth(paths[f]);
      const pose6d::CameraIntrinsics cam = pose6d::io::read_camera(paths[f + 1]);
      std::vector<double> times;
      Located result;
      for (int r = 0; r < warmup + reps; ++r) {
        const pose6d::Stopwatch watch;
        result = locate(depth, cam);
        const double ms = watch.ms();
        if (r >= warmup) times.push_back(ms);
      }
      nlohmann::json frame = {{"depth", paths[f]},
                              {"camera", paths[f + 1]},
                              {"median_ms", median_or_nan(times)},
                              {"times_ms", times},
                              {"plane_inliers", result.plane_inliers},
                              {"clusters", result.clusters},
                              {"largest_points", result.points},
                              {"centroid", nullptr}};
      if (result.found) frame["centroid"] = {result.centroid[0], result.centroid[1], result.centroid[2]};
      frames.push_back(frame);
    }
    const nlohmann::json out = {{"pcl_version", PCL_VERSION_PRETTY}, {"reps", reps}, {"warmup", warmup}, {"frames", frames}};
    std::printf("%s\n", out.dump().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcl_locate: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
