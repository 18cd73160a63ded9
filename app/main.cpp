// accelbench: the command line. Parses arguments, calls study/, prints.
#include <fmt/core.h>

#include <cstdio>
#include <exception>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "accelbench/model/types.hpp"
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
#if defined(__GLIBC__)
  // A Monte Carlo trial allocates and frees a few records of a few hundred kB. With glibc's
  // default (dynamic) thresholds the main thread's heap is trimmed and regrown every trial:
  // a page fault per 4 kB, measured at a third of a one-thread study's time. Fixed thresholds
  // keep freed records in the heap for the next trial.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  CLI::App app{"accelbench: a test bench for accelerometer calibration (simulate, calibrate, study)", "accelbench"};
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
  try {
    return run();
  } catch (const accelbench::Error& e) {
    fmt::print(stderr, "accelbench: error: {}\n", e.what());
    return kExitFailure;
  } catch (const std::exception& e) {
    fmt::print(stderr, "accelbench: internal error: {}\n", e.what());
    return kExitFailure;
  }
}
