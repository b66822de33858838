#pragma once
// Helpers shared by the test programs: where the real data is, temporary folders, running the CLI.
#include <gtest/gtest.h>

#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pose6d/core/mesh.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::test {

// Path of a file under ../shared/data. When that folder is absent the calling test is skipped
// with a message, unless POSE6D_REQUIRE_SHARED_DATA=1 (CI sets it), which makes it a failure.
std::string shared_data(const std::string& relative);
bool have_shared_data();

// A fresh, empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// An unorganised cloud (height 1) of the given points, NaN and infinite ones included as they are.
// Distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5), and from p
// to the nearest face of a mesh by brute force: the independent check of a point's place on a surface.
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);
double distance_to_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& p);
PointCloud cloud_of(const std::vector<Eigen::Vector3f>& points);

// Writes text to a file (for malformed-input tests).
void write_text(const std::string& path, const std::string& text);
std::string read_text(const std::string& path);

// Runs the pose6d CLI with the given arguments; returns its exit code, captures stdout+stderr.
struct CliResult {
  int exit_code = -1;
  std::string output;
};
CliResult run_cli(const std::string& args);

// Runs f, which must throw E; returns the exception's message ("" and a test failure otherwise).
template <class E, class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no exception thrown";
  return "";
}

inline void expect_contains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
}

// f must throw E with a message containing every one of parts.
template <class E, class F>
void expect_error(F f, const std::vector<std::string>& parts) {
  const std::string message = message_of<E>(f);
  for (const std::string& part : parts) expect_contains(message, part);
}

}  // namespace pose6d::test

// Skips the current test when ../shared/data is missing (fails instead under CI's requirement).
#define POSE6D_REQUIRE_DATA()                                                                  \
  do {                                                                                       \
    if (!::pose6d::test::have_shared_data()) {                                               \
      const char* req = std::getenv("POSE6D_REQUIRE_SHARED_DATA");                           \
      if (req != nullptr && std::string(req) == "1") FAIL() << "../shared/data is required"; \
      GTEST_SKIP() << "../shared/data not found at " POSE6D_SHARED_DATA;                     \
    }                                                                                        \
  } while (0)
