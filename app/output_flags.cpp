#include "output_flags.hpp"

#include <sys/stat.h>

#include <sstream>

namespace accelbench::app {

void add_output_flags(CLI::App* sub, OutputFlags& f, const std::string& force_help) {
  f.command = sub;
  if (!force_help.empty()) sub->add_flag("--force", f.force, force_help);
  sub->add_option("--max-memory", f.max_memory,
                  "refuse inputs whose estimated memory exceeds SIZE (e.g. 2G, 512M; default: half of this "
                  "machine's memory)");
}

study::OutputDir open_output_dir(const OutputFlags& f, const std::string& dir, const study::OutputKind& kind,
                                 const std::vector<std::string>& inputs) {
  std::string id;
  if (f.command) {
    std::istringstream lines(f.command->config_to_str(false, false));
    for (std::string l; std::getline(lines, l);)
      if (l.rfind("force", 0) != 0 && l.rfind("max-memory", 0) != 0) id += l + "\n";
  }
  for (const auto& in : inputs) {
    struct stat st {};
    if (in.empty() || ::stat(in.c_str(), &st) != 0) continue;
    id += in + " " + std::to_string(st.st_size) + " " + std::to_string(st.st_mtim.tv_sec) + "." +
          std::to_string(st.st_mtim.tv_nsec) + "\n";
  }
  study::OutputDirOptions o;
  o.identity = id;
  o.force = f.force;
  o.inputs = inputs;
  return study::OutputDir(dir, kind, o);
}

}  // namespace accelbench::app
