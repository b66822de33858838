#include "weights_file.hpp"

#include <torch/serialize.h>

#include <utility>
#include <vector>

#include "pose6d/core/error.hpp"

namespace pose6d::learn::detail {

void save_weights(const std::shared_ptr<torch::nn::Module>& net, const std::string& path) {
  try {
    torch::serialize::OutputArchive archive;
    net->save(archive);
    archive.save_to(path);
  } catch (const c10::Error& e) {
    throw IoError(path, "cannot write the weights (" + std::string(e.what_without_backtrace()) + ")");
  }
}

void load_weights(const std::shared_ptr<torch::nn::Module>& net, const std::string& path, const std::string& shape) {
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
  for (const auto& item : net->named_parameters()) expected.emplace_back(item.key(), item.value().sizes().vec());
  for (const auto& item : net->named_buffers()) expected.emplace_back(item.key(), item.value().sizes().vec());
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    net->load(archive);
  } catch (const c10::Error& e) {
    throw FormatError(path, "not the weights of the network of model.json (" +
                      std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  }
  std::size_t k = 0;
  auto check = [&](const std::string& name, const torch::Tensor& t) {
    if (k >= expected.size() || expected[k].first != name || expected[k].second != t.sizes().vec()) {
      throw FormatError(path, "the weights do not fit the network of model.json (tensor '" + name +
                                  "' has another shape than " + shape + " give)");
    }
    ++k;
  };
  for (const auto& item : net->named_parameters()) check(item.key(), item.value());
  for (const auto& item : net->named_buffers()) check(item.key(), item.value());
}

}  // namespace pose6d::learn::detail
