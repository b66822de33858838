#pragma once
// Fixtures the synth stage's test files share.
#include <cstdint>
#include <map>
#include <vector>

#include "pose6d/synth/synth_object.hpp"

namespace pose6d::test {

// The primitive models make_primitive_objects(seed) makes, built once per seed for the program.
inline const std::vector<synth::SynthObject>& primitive_models(std::uint64_t seed) {
  static std::map<std::uint64_t, std::vector<synth::SynthObject>> made;
  auto it = made.find(seed);
  if (it == made.end()) it = made.emplace(seed, synth::make_primitive_objects(seed)).first;
  return it->second;
}

}  // namespace pose6d::test
