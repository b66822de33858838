#pragma once
// The synth stage's validation helper: throws InvalidArgument(what) unless ok. One copy for the
// stage's files (their parameter checks build the message themselves).
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::synth::detail {

inline void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument(what);
}

}  // namespace pose6d::synth::detail
