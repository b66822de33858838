#pragma once
// Saving and loading a network's weights with the errors the model folder promises
// (model_folder.hpp). Private to the learn stage.
#include <torch/torch.h>

#include <string>

namespace pose6d::learn::detail {

// torch::save of the module's parameters and buffers. Throws IoError naming `path`.
void save_weights(const std::shared_ptr<torch::nn::Module>& net, const std::string& path);

// torch::load into `net`, then a check that every tensor kept the shape `net` had: torch::load
// replaces each tensor by the stored one whatever its shape, so weights of another width would load
// silently. Throws FormatError naming `path` and `shape` (the model.json shape, in words).
void load_weights(const std::shared_ptr<torch::nn::Module>& net, const std::string& path, const std::string& shape);

}  // namespace pose6d::learn::detail
