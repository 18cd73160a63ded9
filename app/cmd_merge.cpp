// accelbench merge: the shards of one study into the summary a single run gives.
#include <fmt/core.h>

#include <memory>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/scale/merge.hpp"
#include "commands.hpp"

namespace accelbench::app {

void register_merge(CLI::App& app, Runner& run) {
  auto* sub = app.add_subcommand("merge", "merge the shards of a study (run --shard I/N) into one summary");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  sub->add_option("shards", *dirs, "shard output directories (each with summary.json and trials.csv)")
      ->required();
  sub->add_option("--out", *out, "output directory of the merged study")->required();
  sub->add_flag("--quiet", *quiet, "no table");
  sub->callback([&run, dirs, out, quiet] {
    run = [dirs, out, quiet]() -> int {
      const study::MergeResult r = study::merge_shards(*dirs, *out);
      if (!*quiet) fmt::print("{}", study::format_summary_table(r.summary));
      fmt::print("merged {} shards, {} trials\nwrote {}\n      {}\n", r.shards, r.trials, r.summary_path,
                 r.trials_path);
      return kExitOk;
    };
  });
}

}  // namespace accelbench::app
