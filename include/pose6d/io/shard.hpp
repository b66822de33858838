#pragma once
// Splitting a dataset run into shards, so that a batch scheduler runs it as N independent jobs
// (`pose6d synth|estimate|eval --shard K/N`) whose outputs join into the single run's
// (`pose6d merge`, io/results_merge.hpp).
//
// The rule: the items of a run (a synthetic dataset's scenes, the frames or target images of an
// estimate or eval run) are numbered 0, 1, ... in the single run's order, and item i belongs to
// shard (i mod N) + 1. Shards are numbered 1..N, as a scheduler's array jobs usually are.
// Round-robin rather than contiguous blocks: neighbouring items are alike in cost (one scene's
// images, one scene's frames), so dealing them out keeps every shard's share of the work within one
// item of the others, and which shard an item goes to depends on i and N only, never on how many
// shards run or in which order.
#include <cstddef>
#include <string>
#include <vector>

namespace pose6d::io {

struct Shard {
  int index = 1;  // K, in 1..count
  int count = 1;  // N >= 1; the default 1/1 is the whole run

  // Throws InvalidArgument naming the field: count >= 1, index in [1, count].
  void validate() const;
  bool whole() const { return count == 1; }
  // Item i (0-based position in the single run's order) belongs to this shard.
  bool holds(std::size_t item) const { return item % static_cast<std::size_t>(count) == static_cast<std::size_t>(index - 1); }
  std::string text() const;  // "K/N"
};

// "K/N" with integers 1 <= K <= N (surrounding blanks allowed). Throws InvalidArgument naming
// `what` (e.g. "--shard") and the text: "--shard '3/2': K must be in 1..N (2), got 3".
Shard parse_shard(const std::string& text, const std::string& what = "shard");

// The items of `items` that belong to the shard, in their order.
template <class T>
std::vector<T> shard_items(const std::vector<T>& items, const Shard& shard) {
  shard.validate();
  std::vector<T> kept;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (shard.holds(i)) kept.push_back(items[i]);
  }
  return kept;
}

}  // namespace pose6d::io
