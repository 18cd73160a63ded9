#pragma once
// `accelbench merge DIR... --out DIR`: shards of one study → the summary a single run gives.
//
// Refuses, naming the shard directories at fault: a missing summary.json or trials.csv (the
// shard failed or never ran), an incomplete shard, shards of different scenarios, seeds,
// accelbench versions, trial counts or shard counts, a shard index given twice, and missing
// shard indices. Merging reads the shards' trials.csv in shard order — the trial order of a
// single run — through the same reduction, so the merged summary.json equals a single
// process's byte for byte, timing keys aside.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace accelbench::study {

struct MergeResult {
  nlohmann::ordered_json summary;
  std::uint64_t trials = 0;
  int shards = 0;
  std::string summary_path, trials_path;
};

MergeResult merge_shards(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

}  // namespace accelbench::study
