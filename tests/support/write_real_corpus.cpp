// write_real_corpus DIR [NAME...]: writes each class of the real-data corpus (all without names)
// as DIR/<name>.{csv,txt} with DIR/<name>.truth (the units option and the intrinsic truth), for
// scripts/real_data_figures.sh. The ten-million-sample file only when named.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "support/real_corpus.hpp"

using namespace accelbench;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: write_real_corpus DIR [NAME...]\n");
    return 2;
  }
  try {
    const corpus::fs::path dir = argv[1];
    corpus::fs::create_directories(dir);
    std::vector<corpus::CaseSpec> cases = corpus::corpus_cases();
    cases.push_back(corpus::ten_million_case());
    const std::vector<std::string> names(argv + 2, argv + argc);
    for (const corpus::CaseSpec& c : cases) {
      const bool named = std::find(names.begin(), names.end(), c.name) != names.end();
      if (names.empty() ? c.name == corpus::ten_million_case().name : !named) continue;
      const corpus::CaseTruth t = corpus::write_case(c, dir / corpus::file_name(c));
      std::FILE* f = std::fopen((dir / (c.name + ".truth")).c_str(), "w");
      if (!f) throw Error("cannot write the truth of " + c.name);
      const model::Intrinsic& in = t.intrinsic;
      std::fprintf(f, "file %s\nunits %s\nsamples %zu\nposes %zu\n", corpus::file_name(c).c_str(),
                   t.units_option.empty() ? "mps2" : t.units_option.substr(8).c_str(), t.samples, t.poses);
      std::fprintf(f, "gain %.10g %.10g %.10g\nangles_rad %.10g %.10g %.10g\nbias %.10g %.10g %.10g\n",
                   in.gain(0), in.gain(1), in.gain(2), in.angle_xy_rad, in.angle_xz_rad, in.angle_yz_rad,
                   in.bias_mps2(0), in.bias_mps2(1), in.bias_mps2(2));
      std::fclose(f);
      std::printf("%s: %zu samples\n", c.name.c_str(), t.samples);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_real_corpus: %s\n", e.what());
    return 1;
  }
  return 0;
}
