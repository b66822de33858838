#pragma once
// What several of the learn stage's test files set up: small sample sources and a few seconds of
// training (70 frames of 64 points, a narrow network).
#include <string>

#include "pose6d/learn/primitive_samples.hpp"
#include "pose6d/learn/training.hpp"

namespace pose6d::learn::test {

inline SampleSourceParams small(int points = 64) {
  SampleSourceParams p;
  p.points = points;
  p.variants = 2;
  p.seed = 3;
  return p;
}

inline TrainParams tiny(const std::string& out, int epochs) {
  TrainParams p;
  p.classifier.points = 64;
  p.classifier.global_features = 128;
  p.data.variants = 2;
  p.train_frames = 70;
  p.validation_frames = 14;
  p.epochs = epochs;
  p.batch = 16;
  p.seed = 4;
  p.out_dir = out;
  return p;
}

}  // namespace pose6d::learn::test
