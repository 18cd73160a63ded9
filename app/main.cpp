// accelbench: the command line. Parses arguments, calls study/, prints.
#include <fmt/core.h>

#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "accelbench/model/types.hpp"  // accelbench::Error, the one error type of every library
#include "accelbench/study/sys/memory.hpp"
#include "commands.hpp"

namespace accelbench::app {
Runner not_built(const char* name) {
  return [name] {
    fmt::print(stderr, "accelbench {}: not built yet in this version\n", name);
    return kExitNotBuilt;
  };
}
}  // namespace accelbench::app

int main(int argc, char** argv) {
  using namespace accelbench::app;
  accelbench::study::keep_freed_memory();
  CLI::App app{"accelbench: a test bench for accelerometer calibration (simulate, calibrate, study)",
               "accelbench"};
  app.set_version_flag("--version", std::string("accelbench ") + ACCELBENCH_VERSION);
  app.require_subcommand(0, 1);
  Runner run;
  register_simulate(app, run);
  register_calibrate(app, run);
  register_apply(app, run);
  register_tilt(app, run);
  register_allan(app, run);
  register_run(app, run);
  register_sweep(app, run);
  register_regress(app, run);
  register_merge(app, run);
  register_slurm(app, run);
  register_design(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "accelbench: {}\n", e.what());
    return e.get_exit_code() == 0 ? 1 : e.get_exit_code();
  }
  if (!run) {
    fmt::print("{}", app.help());
    return kExitOk;
  }
  const auto chosen = app.get_subcommands();
  const std::string command = chosen.empty() ? std::string("accelbench") : chosen.front()->get_name();
  try {
    return run();
  } catch (const std::bad_alloc&) {
    // Not an internal error: the inputs asked for more than the machine gave.
    fmt::print(
        stderr,
        "accelbench {}: out of memory (an allocation failed); give it smaller inputs (a shorter record, "
        "a lower rig.physics_rate_hz or sensor.sample_rate_hz, fewer --threads) or more memory\n",
        command);
    return kExitFailure;
  } catch (const accelbench::Error& e) {
    fmt::print(stderr, "accelbench: error: {}\n", e.what());
    return kExitFailure;
  } catch (const std::exception& e) {
    fmt::print(stderr, "accelbench: internal error: {}\n", e.what());
    return kExitFailure;
  }
}
