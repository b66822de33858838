#include "pose6d/io/results_merge.hpp"

#include <algorithm>
#include <map>
#include <tuple>

#include "pose6d/core/error.hpp"

namespace pose6d::io {

std::vector<BopResult> merge_results(const std::vector<ResultsFile>& files) {
  if (files.empty()) throw InvalidArgument("merge: no results file given");
  // Which file holds each (scene, image, object): a key in two files is an overlap.
  std::map<std::tuple<int, int, int>, std::size_t> owner;
  std::vector<BopResult> rows;
  for (std::size_t f = 0; f < files.size(); ++f) {
    for (const BopResult& r : files[f].rows) {
      const auto [it, fresh] = owner.try_emplace({r.scene_id, r.im_id, r.obj_id}, f);
      if (!fresh && it->second != f) {
        const std::string first = files[it->second].path, second = files[f].path;
        throw InvalidArgument("merge: scene " + std::to_string(r.scene_id) + ", image " + std::to_string(r.im_id) +
                              ", object " + std::to_string(r.obj_id) + " has rows in both " + first + " and " +
                              second + (first == second ? " (the same file given twice)" : " (shards that overlap?)"));
      }
      rows.push_back(r);
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const BopResult& a, const BopResult& b) {
    return std::tie(a.scene_id, a.im_id) < std::tie(b.scene_id, b.im_id);
  });
  return rows;
}

std::vector<BopResult> merge_results_csvs(const std::vector<std::string>& paths) {
  std::vector<ResultsFile> files;
  for (const std::string& path : paths) files.push_back({path, read_results_csv(path)});
  return merge_results(files);
}

}  // namespace pose6d::io
