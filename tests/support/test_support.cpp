#include "test_support.hpp"

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace pose6d::test {

bool have_shared_data() { return std::filesystem::is_directory(POSE6D_SHARED_DATA); }

std::string shared_data(const std::string& relative) {
  return (std::filesystem::path(POSE6D_SHARED_DATA) / relative).string();
}

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("pose6d_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliResult run_cli(const std::string& args) {
  CliResult result;
  const std::string command = std::string("\"") + POSE6D_CLI + "\" " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

PointCloud cloud_of(const std::vector<Eigen::Vector3f>& points) {
  PointCloud c;
  for (const Eigen::Vector3f& p : points) {
    c.x.push_back(p.x());
    c.y.push_back(p.y());
    c.z.push_back(p.z());
  }
  c.width = static_cast<std::uint32_t>(c.x.size());
  return c;
}

}  // namespace pose6d::test
