#pragma once
// The frames of the registration benchmarks on the cluttered synthetic tabletop, shared by
// bench/eval_register_clutter.cpp (pose6d) and bench/compare_register_opencv.cpp (OpenCV's PPF), so
// that both see the same images: the layout of
//   pose6d synth --layout clutter --objects ../shared/data/lmo/models --sensor kinect --distractors 2
//                --seed SEED --images IMAGES_PER_SCENE --scenes ... --no-rgb
// (the LM-O models, Kinect noise, 5-8 targets and the distractors per scene), made in memory by
// synth::FrameGenerator from the same SynthParams. The models are loaded here with their BOP
// symmetries (lmo_models below), not as that command loads them, so byte equality with its files is
// not claimed and not checked; eval_register_clutter --write saves these frames themselves. Frame n is image n mod images_per_scene of scene n / images_per_scene.
#include <cstdint>
#include <string>
#include <vector>

#include "bench_data.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"

namespace pose6d::bench {

struct ClutterFrameSet {
  std::uint64_t seed = 7;    // the benchmark's seed (tuning, if any, on another one)
  int frames = 100;
  int images_per_scene = 5;  // cameras per arrangement
  int distractors = 2;       // non-target primitives per scene
};

inline synth::SynthParams clutter_synth_params(const ClutterFrameSet& set) {
  synth::SynthParams sp;
  sp.layout = synth::LayoutKind::clutter;
  sp.sensor.kind = synth::SensorKind::kinect;
  sp.seed = set.seed;
  sp.render.shade = false;  // depth only, as --no-rgb
  sp.write_masks = false;
  sp.clutter.distractors = set.distractors;
  sp.images_per_scene = set.images_per_scene;
  sp.scenes = (set.frames + set.images_per_scene - 1) / set.images_per_scene;
  return sp;
}

// The LM-O models (metres, with their symmetries): what the frames show and what is searched.
inline model::ModelDatabase lmo_models() { return model::load_bop_models(shared_data("lmo")); }

}  // namespace pose6d::bench
