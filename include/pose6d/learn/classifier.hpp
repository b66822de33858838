#pragma once
// The PointNet classifier of [PointNetGrasp] section 3.4 (input and feature T-Nets, shared MLPs,
// max pooling, log-softmax, eq. 3.5): which of the seven primitives a segmented object is. Runs on
// the CPU with libtorch; this header is torch-free (the network lives in the stage's sources).
//
// A trained classifier is a model folder (model_folder.hpp): `save` writes it, `load` reads it back
// and refuses a folder of another format version or with a file missing, naming the file.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pose6d/learn/object_points.hpp"

namespace pose6d::learn {

struct ClassifierConfig {
  int points = 256;           // points per object, the network's fixed input size ([PointNetGrasp]: 1024), in [16, 8192]
  int global_features = 256;  // width g of the global feature ([PointNet]: 1024); every other layer
                              // is a fixed fraction of it (g / 16 ... g / 2), so g is a multiple of
                              // 16 in [64, 2048]
  // Width p of the per-point features: the first shared MLP's (3 -> p -> p), the feature T-Net's
  // (p x p) and the second MLP's start (p -> 2p -> g); the T-Nets' own point layers are k -> p -> 2p
  // -> g. [PointNet]: 64 at g = 1024. 0: g / 16 (the fixed fraction of the model folders before
  // there was a choice); else in [4, g]. The cost per point grows about with p * g.
  int point_features = 0;
  int classes = 7;            // [PointNetGrasp]'s seven primitives, in synth::kPrimitiveKinds order; >= 2
  double dropout = 0.3;       // before the last layer while training ([PointNet]: keep ratio 0.7), in [0, 1)
  // Beyond [PointNetGrasp]: the object's radius (r of eq. 3.8, which the normalisation divides out)
  // concatenated to the global feature before the fully connected layers, so that size counts.
  bool size_feature = true;

  // p: point_features, or g / 16 where it is 0.
  int point_width() const { return point_features > 0 ? point_features : global_features / 16; }

  // Throws InvalidArgument naming the field, the allowed range and the value.
  void validate() const;
};

struct ClassPrediction {
  int label = -1;                    // the most probable class
  float probability = 0.0f;          // its probability
  std::vector<float> probabilities;  // every class's, summing to 1
};

class PointNetClassifier {
 public:
  // A fresh network, weights initialised from `seed`. Throws what config.validate() throws.
  explicit PointNetClassifier(const ClassifierConfig& config, std::uint64_t seed = 0);
  ~PointNetClassifier();
  PointNetClassifier(PointNetClassifier&&) noexcept;
  PointNetClassifier& operator=(PointNetClassifier&&) noexcept;

  const ClassifierConfig& config() const;

  // Inference (evaluation mode, no gradients): deterministic for the same weights and inputs on one
  // thread. Throws InvalidArgument naming the object whose point count is not config().points.
  std::vector<ClassPrediction> classify(const std::vector<ObjectPoints>& objects) const;

  // Writes the model folder (created if missing): model.json and classifier.pt. Throws IoError.
  void save(const std::string& dir) const;
  // Reads a folder `save` wrote. Throws IoError naming a missing file, FormatError naming the file
  // for another format version, another task, or weights that do not fit the stated shape.
  static PointNetClassifier load(const std::string& dir);

  // The network itself, for the learn stage's own sources (training.cpp); its type is private.
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace pose6d::learn
