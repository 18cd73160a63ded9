#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself on the parent app.
// A registration binds the options and, when the subcommand is chosen, sets `run`.
#include <CLI/CLI.hpp>
#include <functional>

namespace accelbench::app {

using Runner = std::function<int()>;

/// Exit codes shared by every command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;        ///< a run failed (bad input, failed solve, regression)
inline constexpr int kExitNotBuilt = 2;       ///< subcommand not available yet
inline constexpr int kExitInterrupted = 130;  ///< SIGINT/SIGTERM; partial results written

void register_simulate(CLI::App& app, Runner& run);
void register_calibrate(CLI::App& app, Runner& run);
void register_apply(CLI::App& app, Runner& run);
void register_tilt(CLI::App& app, Runner& run);
void register_allan(CLI::App& app, Runner& run);
void register_run(CLI::App& app, Runner& run);
void register_sweep(CLI::App& app, Runner& run);
void register_regress(CLI::App& app, Runner& run);
void register_merge(CLI::App& app, Runner& run);
void register_slurm(CLI::App& app, Runner& run);
void register_design(CLI::App& app, Runner& run);

/// For subcommands that are declared but not built yet: one line, exit 2.
Runner not_built(const char* name);

}  // namespace accelbench::app
