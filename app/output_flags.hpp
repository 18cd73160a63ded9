#pragma once
// What every command that writes files takes besides its own options: --force (replace what is
// in --out; sys/output_dir.hpp) and --max-memory (sys/memory.hpp).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "accelbench/study/sys/output_dir.hpp"

namespace accelbench::app {

struct OutputFlags {
  bool force = false;
  std::string max_memory;
  const CLI::App* command = nullptr;  ///< the subcommand, whose options make the output's identity
};

/// Registers --max-memory and (unless force_help is empty) --force on sub.
void add_output_flags(CLI::App* sub, OutputFlags& flags,
                      const std::string& force_help =
                          "replace what is in --out (this command's earlier outputs "
                          "are removed first; other files are left alone)");

/// The output directory of a data command (calibrate, tilt, allan), taken once its inputs are
/// read: its identity is the command's options as given (without --force and --max-memory) and
/// each input file's size and modification time, so a rerun with the same options and files
/// replaces its earlier output and anything else is refused without --force. inputs are never
/// removed or overwritten.
study::OutputDir open_output_dir(const OutputFlags& flags, const std::string& dir,
                                 const study::OutputKind& kind, const std::vector<std::string>& inputs);

}  // namespace accelbench::app
