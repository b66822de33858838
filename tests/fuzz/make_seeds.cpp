// Writes the seed corpora of the fuzz targets from the real files in ../shared/data:
//   pose6d_fuzz_seeds SHARED_DATA_DIR CORPUS_DIR
// makes CORPUS_DIR/<target>/ for every target. The real files are too large to be good seeds
// (libFuzzer mutates small inputs far faster), so each is cut down with pose6d's own readers and
// writers to a small valid file in every encoding the reader supports (an organised 16 x 12 window
// of a PCD scene, the first faces of a PLY model, a 32 x 24 crop of an image, the first entries of
// a BOP JSON file), and the first bytes of the original are added as they are (real headers, real
// property lists, and a truncated body). Nothing is copied into the repository.
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/lzf.hpp"
#include "pose6d/io/obj.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/io/pose_json.hpp"

namespace fs = std::filesystem;
using namespace pose6d;

namespace {

fs::path g_data;
fs::path g_corpus;
std::map<std::string, int> g_counts;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

fs::path seed_path(const std::string& target, const std::string& name) {
  const fs::path dir = g_corpus / target;
  fs::create_directories(dir);
  ++g_counts[target];
  return dir / name;
}

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  std::ofstream out(seed_path(target, name), std::ios::binary);
  out << bytes;
}

// The first `n` bytes, cut back to the last line end when `whole_lines` (text formats).
std::string head(const fs::path& path, std::size_t n, bool whole_lines) {
  std::string bytes = slurp(path).substr(0, n);
  if (whole_lines && bytes.size() == n) {
    const std::size_t eol = bytes.rfind('\n');
    if (eol != std::string::npos) bytes.resize(eol + 1);
  }
  return bytes;
}

std::string stem(const fs::path& p) { return p.stem().string(); }

// ---------------------------------------------------------------------------------------------

// A w x h window at the centre of an organised cloud (or the first w * h points of any other).
PointCloud crop(const PointCloud& c, std::uint32_t w, std::uint32_t h) {
  PointCloud out;
  const bool organised = c.height > 1 && c.width >= w && c.height >= h;
  const std::uint32_t u0 = organised ? (c.width - w) / 2 : 0;
  const std::uint32_t v0 = organised ? (c.height - h) / 2 : 0;
  std::vector<std::size_t> keep;
  if (organised) {
    for (std::uint32_t v = v0; v < v0 + h; ++v)
      for (std::uint32_t u = u0; u < u0 + w; ++u) keep.push_back(std::size_t{v} * c.width + u);
    out.width = w;
    out.height = h;
  } else {
    for (std::size_t i = 0; i < std::min<std::size_t>(c.size(), std::size_t{w} * h); ++i) keep.push_back(i);
    out.width = static_cast<std::uint32_t>(keep.size());
    out.height = 1;
  }
  for (const std::size_t i : keep) {
    out.x.push_back(c.x[i]);
    out.y.push_back(c.y[i]);
    out.z.push_back(c.z[i]);
    if (c.has_color()) out.rgba.push_back(c.rgba[i]);
    if (c.has_normals()) {
      out.nx.push_back(c.nx[i]);
      out.ny.push_back(c.ny[i]);
      out.nz.push_back(c.nz[i]);
    }
    if (c.has_labels()) out.label.push_back(c.label[i]);
  }
  return out;
}

void pcd_seeds(const fs::path& tmp) {
  std::vector<fs::path> files = {"pcl/bun0.pcd", "pcl/milk.pcd", "pcl/milk_color.pcd", "pcl/sac_plane_test.pcd",
                                 "pcl/milk_cartoon_all_small_clorox.pcd", "pcl/table_scene_mug_stereo_textured.pcd",
                                 "pcl/correspondence_grouping/milk_model.pcd", "mosd/test/test0.pcd",
                                 "mosd/test/test43.pcd", "mosd/test/test55.pcd"};
  for (const fs::path& rel : files) {
    const fs::path path = g_data / rel;
    if (!fs::exists(path)) continue;
    // The real header and the start of the body (ascii: whole lines; binary: a truncated body).
    put("fuzz_pcd", "head_" + stem(path) + ".pcd", head(path, 2048, false));
    const PointCloud small = crop(io::read_pcd(path.string()), 16, 12);
    for (const auto& [encoding, name] : {std::pair{io::PcdEncoding::ascii, "ascii"},
                                         std::pair{io::PcdEncoding::binary, "binary"},
                                         std::pair{io::PcdEncoding::binary_compressed, "compressed"}}) {
      const fs::path out = tmp / "seed.pcd";
      io::write_pcd(out.string(), small, encoding);
      const std::string bytes = slurp(out);
      put("fuzz_pcd", stem(path) + "_" + name + ".pcd", bytes);
      if (encoding == io::PcdEncoding::binary_compressed) {
        // The LZF stream alone, behind its expected size in 2 bytes, for fuzz_lzf (the 16 x 12 crops
        // expand to less than 64 KiB).
        const std::size_t data = bytes.find("DATA binary_compressed\n") + 23;
        put("fuzz_lzf", stem(path) + ".lzf", bytes.substr(data + 4, 2) + bytes.substr(data + 8));
      }
    }
  }
}

// The first `faces` faces of a mesh and the vertices they use, renumbered.
TriangleMesh first_faces(const TriangleMesh& m, std::size_t faces) {
  TriangleMesh out;
  std::map<std::uint32_t, std::uint32_t> index;
  for (std::size_t f = 0; f < std::min(faces, m.faces.size()); ++f) {
    std::array<std::uint32_t, 3> face{};
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = m.faces[f][k];
      auto it = index.find(v);
      if (it == index.end()) {
        it = index.emplace(v, static_cast<std::uint32_t>(out.vertices.size())).first;
        out.vertices.push_back(m.vertices[v]);
        if (m.has_normals()) out.normals.push_back(m.normals[v]);
        if (m.has_colors()) out.colors.push_back(m.colors[v]);
      }
      face[k] = it->second;
    }
    out.faces.push_back(face);
  }
  return out;
}

// pose6d writes little-endian only: a big-endian file with a list of uint vertex indices and a
// double property, for the reader's other byte order and types.
std::string big_endian_ply(const TriangleMesh& m) {
  std::string out = "ply\nformat binary_big_endian 1.0\nelement vertex " + std::to_string(m.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty double quality\n"
                    "element face " + std::to_string(m.faces.size()) +
                    "\nproperty list uchar uint vertex_indices\nend_header\n";
  const auto put_be = [&out](const void* p, std::size_t n) {
    for (std::size_t i = n; i-- > 0;) out += static_cast<const char*>(p)[i];
  };
  for (const Eigen::Vector3f& v : m.vertices) {
    for (int k = 0; k < 3; ++k) put_be(&v[k], 4);
    const double quality = 0.5;
    put_be(&quality, 8);
  }
  for (const auto& f : m.faces) {
    out += static_cast<char>(3);
    for (const std::uint32_t v : f) put_be(&v, 4);
  }
  return out;
}

// An OBJ of the mesh, with every face-corner form the reader accepts.
std::string obj_text(const TriangleMesh& m) {
  std::ostringstream out;
  out << "# pose6d fuzz seed\nmtllib seed.mtl\no seed\n";
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3f& v = m.vertices[i];
    out << "v " << v.x() << ' ' << v.y() << ' ' << v.z();
    if (m.has_colors() && i % 2 == 0) {
      for (const std::uint8_t c : m.colors[i]) out << ' ' << c / 255.0;
    }
    out << '\n';
  }
  for (const Eigen::Vector3f& n : m.normals) out << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
  out << "vt 0.5 0.5\ng part\nusemtl stone\ns 1\n";
  const bool normals = m.has_normals();
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    out << 'f';
    for (const std::uint32_t v : m.faces[f]) {
      const std::size_t i = v + 1;
      switch (f % 4) {
        case 0: out << ' ' << i; break;
        case 1: out << ' ' << i << "/1"; break;
        case 2: out << ' ' << i << (normals ? "//" + std::to_string(i) : ""); break;
        default: out << ' ' << static_cast<long>(i) - static_cast<long>(m.vertices.size()) - 1; break;  // negative
      }
    }
    out << '\n';
  }
  return out.str();
}

void mesh_seeds(const fs::path& tmp) {
  for (const char* rel : {"lmo/models/obj_000001.ply", "lmo/models/obj_000010.ply", "lmo/models_eval/obj_000005.ply",
                          "lmo/models_eval/obj_000011.ply", "meshes/bunny/bun_zipper_res3.ply"}) {
    const fs::path path = g_data / rel;
    if (!fs::exists(path)) continue;
    const std::string name = fs::path(rel).parent_path().filename().string() + "_" + stem(path);
    put("fuzz_ply", "head_" + name + ".ply", head(path, 2048, false));
    const TriangleMesh small = first_faces(io::read_ply_mesh(path.string()), 24);
    for (const auto& [encoding, suffix] : {std::pair{io::PlyEncoding::ascii, "ascii"},
                                           std::pair{io::PlyEncoding::binary_little_endian, "binary"}}) {
      const fs::path out = tmp / "seed.ply";
      io::write_ply(out.string(), small, encoding);
      put("fuzz_ply", name + "_" + suffix + ".ply", slurp(out));
    }
    put("fuzz_ply", name + "_big_endian.ply", big_endian_ply(small));
    put("fuzz_obj", name + ".obj", obj_text(small));
  }
  for (const char* rel : {"meshes/pybullet/bunny.obj", "meshes/pybullet/duck.obj", "meshes/ycb/004_sugar_box_textured.obj"}) {
    const fs::path path = g_data / rel;
    if (!fs::exists(path)) continue;
    put("fuzz_obj", "head_" + stem(path) + ".obj", head(path, 4096, true));
    const TriangleMesh small = first_faces(io::read_obj(path.string()), 24);
    put("fuzz_obj", stem(path) + "_small.obj", obj_text(small));
  }
}

// A 32 x 24 crop at the image centre.
cv::Mat centre_crop(const cv::Mat& m) {
  const int w = std::min(32, m.cols);
  const int h = std::min(24, m.rows);
  return m(cv::Rect((m.cols - w) / 2, (m.rows - h) / 2, w, h)).clone();
}

std::string encoded(const cv::Mat& m, const std::string& extension) {
  std::vector<unsigned char> bytes;
  cv::imencode(extension, m, bytes);
  return std::string(bytes.begin(), bytes.end());
}

void image_seeds() {
  for (const char* rel : {"lmo/test/000002/depth/000003.png", "tum/TUM_depth.png", "7scenes/frame-000150.depth.png",
                          "pcl/grabber_sequences/tiff/frame_20121214T142255.814212_depth.tiff"}) {
    const fs::path path = g_data / rel;
    if (!fs::exists(path)) continue;
    const cv::Mat depth = centre_crop(cv::imread(path.string(), cv::IMREAD_ANYDEPTH));
    put("fuzz_image", stem(path) + "_depth16.png", encoded(depth, ".png"));
    put("fuzz_image", stem(path) + "_depth16.tiff", encoded(depth, ".tiff"));
  }
  for (const char* rel : {"lmo/test/000002/rgb/000003.png", "tum/TUM_color.png", "7scenes/frame-000150.color.png",
                          "pcl/grabber_sequences/tiff/frame_20121214T142255.814212_rgb.tiff"}) {
    const fs::path path = g_data / rel;
    if (!fs::exists(path)) continue;
    const cv::Mat colour = centre_crop(cv::imread(path.string(), cv::IMREAD_COLOR));
    put("fuzz_image", stem(path) + "_rgb8.png", encoded(colour, ".png"));
    put("fuzz_image", stem(path) + "_rgb8.jpg", encoded(colour, ".jpg"));
    put("fuzz_image", stem(path) + "_rgb8.tiff", encoded(colour, ".tiff"));
    cv::Mat grey, colour16;
    cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
    put("fuzz_image", stem(path) + "_grey8.png", encoded(grey, ".png"));
    colour.convertTo(colour16, CV_16U, 257.0);
    put("fuzz_image", stem(path) + "_rgb16.png", encoded(colour16, ".png"));
  }
  // The first bytes of a real PNG: signature, IHDR and the start of its data.
  const fs::path png = g_data / "lmo/test/000002/depth/000003.png";
  if (fs::exists(png)) put("fuzz_image", "head_000003.png", head(png, 1024, false));
}

void json_seeds(const fs::path& tmp) {
  const fs::path lmo = g_data / "lmo";
  const fs::path scene = lmo / "test/000002";
  for (const char* rel : {"camera.json", "sam6d_example_camera.json"}) {
    if (fs::exists(lmo / rel)) put("fuzz_camera_json", rel, slurp(lmo / rel));
  }
  io::write_camera_json((tmp / "d435.json").string(), CameraIntrinsics::realsense_d435());
  put("fuzz_camera_json", "d435.json", slurp(tmp / "d435.json"));
  if (!fs::exists(scene / "scene_camera.json")) return;

  // First few entries of each file, written back with pose6d's writers (the BOP layout).
  const auto cameras = io::read_scene_camera((scene / "scene_camera.json").string());
  std::map<int, io::SceneCamera> few_cameras(cameras.begin(), std::next(cameras.begin(), 3));
  io::write_scene_camera((tmp / "sc.json").string(), few_cameras);
  put("fuzz_scene_camera", "lmo_scene_camera_3.json", slurp(tmp / "sc.json"));
  // With a camera pose and a view level, which LM-O's file lacks.
  io::SceneCamera posed = few_cameras.begin()->second;
  posed.T_cam_world = Eigen::Isometry3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  posed.T_cam_world->translation() = Eigen::Vector3d(0.1, -0.2, 0.9);
  posed.view_level = 2;
  io::write_scene_camera((tmp / "sc.json").string(), {{7, posed}});
  put("fuzz_scene_camera", "posed_scene_camera.json", slurp(tmp / "sc.json"));
  // One scene_camera entry is also a camera JSON.
  const std::string one = slurp(tmp / "sc.json");
  const std::size_t brace = one.find('{', 1);
  put("fuzz_camera_json", "scene_camera_entry.json", one.substr(brace, one.rfind('}', one.size() - 3) + 1 - brace));

  const auto gt = io::read_scene_gt((scene / "scene_gt.json").string());
  io::write_scene_gt((tmp / "gt.json").string(), {gt.begin(), std::next(gt.begin(), 3)});
  put("fuzz_scene_gt", "lmo_scene_gt_3.json", slurp(tmp / "gt.json"));
  io::write_pose_json((tmp / "pose.json").string(), gt.begin()->second.front().T_cam_obj);
  put("fuzz_pose_json", "lmo_gt_pose.json", slurp(tmp / "pose.json"));
  put("fuzz_pose_json", "matrix.json", "{\"matrix\": [[0, -1, 0, 0.1], [1, 0, 0, 0.2], [0, 0, 1, 0.3], [0, 0, 0, 1]]}\n");

  const auto info = io::read_scene_gt_info((scene / "scene_gt_info.json").string());
  io::write_scene_gt_info((tmp / "info.json").string(), {info.begin(), std::next(info.begin(), 3)});
  put("fuzz_scene_gt_info", "lmo_scene_gt_info_3.json", slurp(tmp / "info.json"));

  for (const char* rel : {"models/models_info.json", "models_eval/models_info.json"}) {
    if (fs::exists(lmo / rel)) put("fuzz_models_info", fs::path(rel).parent_path().string() + "_models_info.json", slurp(lmo / rel));
  }
  const auto targets = io::read_targets((lmo / "test_targets_bop19.json").string());
  io::write_targets((tmp / "targets.json").string(), {targets.begin(), targets.begin() + 12});
  put("fuzz_targets", "lmo_targets_12.json", slurp(tmp / "targets.json"));
}

void csv_seeds() {
  const fs::path dir = g_data / "bop_results_lmo";
  if (!fs::exists(dir)) return;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    put("fuzz_results_csv", stem(entry.path()).substr(0, 24) + ".csv", head(entry.path(), 1500, true));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SHARED_DATA_DIR CORPUS_DIR\n", argv[0]);
    return 2;
  }
  g_data = argv[1];
  g_corpus = argv[2];
  if (!fs::is_directory(g_data)) {
    std::fprintf(stderr, "%s: no such folder (the seeds come from ../shared/data)\n", argv[1]);
    return 1;
  }
  const fs::path tmp = g_corpus / ".tmp";
  try {
    fs::create_directories(tmp);
    pcd_seeds(tmp);
    mesh_seeds(tmp);
    image_seeds();
    json_seeds(tmp);
    csv_seeds();
    fs::remove_all(tmp);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pose6d_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  for (const auto& [target, count] : g_counts) std::printf("%-20s %3d seeds\n", target.c_str(), count);
  return 0;
}
