#pragma once
// The body of the fuzz_writers target, shared with the regression test that replays its corpus
// (tests/app/test_fuzz_regressions.cpp): arbitrary bytes as names, titles and paths, into every
// quoting layer of sys/quote.hpp and the writers that use them, with the invariants checked in
// the process. A broken invariant throws std::logic_error (not accelbench::Error), which
// libFuzzer and gtest report as a crash.
//
// First byte: what (mod 8). The rest: the text.
//   0 gnuplot_quote: no raw line end or NUL; read back by gnuplot's rules, the literal is the
//     text (NUL dropped) and nothing after it
//   1 gnuplot_enhanced_escape: no markup character left unescaped; unescaped, the text
//   2 yaml_scalar: valid UTF-8 reads back through yaml-cpp (map value, block and flow sequence);
//     anything else is refused with an Error
//   3 file_name_component: the safe set, never empty, '.', '..', hidden or option-like, at most
//     120 bytes, unchanged when already safe; the halves of the text map apart
//   4 comment_text: no control byte, valid UTF-8, no trailing backslash, printable text unchanged
//   5 split_command_words: shell-quoted words split back to themselves; a split command quoted
//     again splits to the same words
//   6 gnuplot_script: the text in every title, label and name, raw and escaped, and as the file
//     stem: with its string literals and comments masked, the script is the harmless one's
//   7 injected_yaml and the Slurm scripts: the text as the scenario's name (the YAML reads back
//     to it, with the same keys) and as the scenario path, --set value and executable path (either
//     refused with an Error, or scripts whose lines, literals masked, are the harmless ones' and
//     whose #SBATCH lines come before any command)
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "accelbench/model/types.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/scale/slurm.hpp"
#include "accelbench/study/scenario/draws.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/quote.hpp"

namespace accelbench::fuzz {

namespace writers {

inline void check(bool ok, const std::string& what) {
  if (!ok) throw std::logic_error(what);
}

inline bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    const std::size_t n = b < 0x80             ? 1
                          : (b & 0xE0) == 0xC0 ? 2
                          : (b & 0xF0) == 0xE0 ? 3
                          : (b & 0xF8) == 0xF0 ? 4
                                               : 0;
    if (n == 0 || i + n > s.size()) return false;
    std::uint32_t cp = n == 1 ? b : n == 2 ? (b & 0x1F) : n == 3 ? (b & 0x0F) : (b & 0x07);
    for (std::size_t k = 1; k < n; ++k) {
      const auto c = static_cast<unsigned char>(s[i + k]);
      if ((c & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (c & 0x3F);
    }
    const std::uint32_t min = n == 1 ? 0 : n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n;
  }
  return true;
}

inline std::string without_nul(std::string s) {
  std::string t;
  for (char c : s)
    if (c != '\0') t += c;
  return t;
}

// One gnuplot string literal at s[i] read as gnuplot reads it (single quotes: up to the next
// quote; double quotes: \\ \" \n \t \r and octal \0ooo / \ooo, any other backslash kept); i moves
// past it. Throws logic_error when there is no closed literal.
inline std::string read_gnuplot_literal(std::string_view s, std::size_t& i) {
  check(i < s.size() && (s[i] == '\'' || s[i] == '"'), "no literal");
  const char q = s[i++];
  std::string v;
  for (;; ++i) {
    check(i < s.size(), "unclosed gnuplot literal");
    const char c = s[i];
    if (c == q) {
      ++i;
      return v;
    }
    if (q == '"' && c == '\\' && i + 1 < s.size()) {
      const char e = s[i + 1];
      if (e == '\\' || e == '"')
        v += e, ++i;
      else if (e == 'n')
        v += '\n', ++i;
      else if (e == 't')
        v += '\t', ++i;
      else if (e == 'r')
        v += '\r', ++i;
      else if (e >= '0' && e <= '7') {
        const std::size_t digits = e == '0' ? 4 : 3;
        int value = 0;
        std::size_t k = 0;
        while (k < digits && i + 1 + k < s.size() && s[i + 1 + k] >= '0' && s[i + 1 + k] <= '7')
          value = value * 8 + (s[i + 1 + k] - '0'), ++k;
        v += static_cast<char>(value);
        i += k;
      } else {
        v += c;
      }
      continue;
    }
    v += c;
  }
}

// The script with every string literal replaced by S and every comment by #: what remains is
// the structure a hostile text must not change. Literals follow gnuplot's rules (shell = false)
// or the shell's (single quotes literal, "…" with backslash escapes, backslash outside).
inline std::string masked(std::string_view s, bool shell) {
  std::string out;
  bool line_start = true;
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    if (c == '#' && (!shell || line_start || out.empty() || out.back() == ' ')) {
      // The #SBATCH lines keep their option names (sbatch reads them); other comments go.
      const std::size_t end = s.find('\n', i);
      const std::string_view line =
          s.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i);
      out +=
          line.rfind("#SBATCH --", 0) == 0 ? std::string(line.substr(0, line.find('='))) : std::string("#");
      i = end == std::string_view::npos ? s.size() : end;
      line_start = false;
      continue;
    }
    line_start = c == '\n';
    // A shell word of several quoted parts ('a'\''b') is one S, as one plain part would be.
    const auto literal = [&] {
      if (out.empty() || out.back() != 'S') out += 'S';
    };
    if (!shell && (c == '\'' || c == '"')) {
      (void)read_gnuplot_literal(s, i);
      literal();
    } else if (shell && c == '\'') {
      const std::size_t close = s.find('\'', i + 1);
      check(close != std::string_view::npos, "unclosed shell quote");
      literal();
      i = close + 1;
    } else if (shell && c == '\\' && i + 1 < s.size()) {
      literal();
      i += 2;
    } else {
      out += c;
      ++i;
    }
  }
  return out;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

inline void quote_gnuplot(const std::string& text) {
  const std::string q = study::gnuplot_quote(text);
  for (char c : q) check(c != '\n' && c != '\r' && c != '\0', "gnuplot literal holds a raw line end or NUL");
  std::size_t i = 0;
  check(read_gnuplot_literal(q, i) == without_nul(text), "gnuplot literal does not read back as the text");
  check(i == q.size(), "gnuplot literal ends before its last byte");
  if (q.front() == '"') check(q.find('`') == std::string::npos, "raw backtick inside double quotes");
}

inline void escape_enhanced(const std::string& text) {
  const std::string e = study::gnuplot_enhanced_escape(text);
  std::string back;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (e[i] == '\\') {
      check(i + 1 < e.size(), "lone backslash at the end");
      back += e[++i];
      continue;
    }
    check(std::string_view("^_@&~{}").find(e[i]) == std::string_view::npos,
          "markup character left unescaped");
    back += e[i];
  }
  check(back == text, "escaped text does not unescape to the text");
}

inline void scalar_yaml(const std::string& text) {
  std::string y;
  try {
    y = study::yaml_scalar(text);
  } catch (const Error&) {
    check(!valid_utf8(text), "yaml_scalar refused valid UTF-8");
    return;
  }
  check(valid_utf8(text), "yaml_scalar accepted text that is not UTF-8");
  check(y.find('\n') == std::string::npos, "YAML scalar holds a raw newline");
  try {
    check(YAML::Load("k: " + y + "\n")["k"].as<std::string>() == text, "YAML map value does not read back");
    check(YAML::Load("- " + y + "\n- end\n")[0].as<std::string>() == text,
          "YAML block item does not read back");
    check(YAML::Load("[" + y + ", end]")[0].as<std::string>() == text, "YAML flow item does not read back");
  } catch (const YAML::Exception& ex) {
    throw std::logic_error(std::string("YAML scalar does not parse: ") + ex.what());
  }
}

inline void name_file(const std::string& text) {
  const auto safe_char = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  };
  const auto one = [&](const std::string& t) {
    const std::string c = study::file_name_component(t);
    check(!c.empty() && c != "." && c != ".." && c.size() <= 120, "file name empty, a dot name or too long");
    check(c.front() != '.' && c.front() != '-', "file name hidden or option-like");
    for (char ch : c) check(safe_char(ch), "file name outside [A-Za-z0-9._-]");
    bool safe = !t.empty() && t.size() <= 120 && t.front() != '.' && t.front() != '-';
    for (char ch : t) safe = safe && safe_char(ch);
    if (c == t) check(safe, "unsafe text kept as a file name");
    return c;
  };
  const std::string a = text.substr(0, text.size() / 2), b = text.substr(text.size() / 2);
  const std::string ca = one(a), cb = one(b);
  if (a != b && (ca == a || cb == b)) check(ca != cb, "two texts give one file name");
  (void)one(text);
}

inline void comment(const std::string& text) {
  const std::string c = study::comment_text(text);
  for (char ch : c) check(static_cast<unsigned char>(ch) >= 0x20 && ch != 0x7F, "control byte in a comment");
  check(valid_utf8(c), "comment is not UTF-8");
  check(c.empty() || c.back() != '\\', "comment ends in a backslash");
  for (const std::string_view sep : {"\xc2\x85", "\xe2\x80\xa8", "\xe2\x80\xa9"})
    check(c.find(sep) == std::string::npos, "line separator in a comment");
  bool printable = text.empty() || text.back() != '\\';
  for (char ch : text) printable = printable && ch >= 0x20 && ch < 0x7F;
  if (printable) check(c == text, "printable comment changed");
}

inline void words(const std::string& text) {
  const std::string t = without_nul(text);
  check(study::split_command_words(study::shell_quote(t)) == std::vector<std::string>{t},
        "a shell-quoted word does not split back to itself");
  std::vector<std::string> w;
  try {
    w = study::split_command_words(text);
  } catch (const Error&) {
    return;
  }
  std::string line;
  for (const auto& x : w) line += study::shell_quote(x) + " ";
  check(study::split_command_words(line) == w, "quoted words do not split back to themselves");
}

inline study::plot::Figure figure_of(const std::string& text) {
  study::plot::Figure f;
  f.title = text;
  for (int k = 0; k < 2; ++k) {
    auto& p = f.panels.emplace_back();
    p.title = p.xlabel = p.ylabel = text;
    p.shades.push_back({0.0, 1.0});
    study::plot::Histogram h;
    h.title = text;
    h.values = {0.5, 1.5};
    p.histograms.push_back(h);
    study::plot::Series s;
    s.title = text;
    s.x = {0, 1};
    s.y = {1, 2};
    p.series.push_back(s);
  }
  return f;
}

inline void plot_script(const std::string& text) {
  // An empty figure title leaves out the multiplot title: the harmless one is empty too.
  static const std::string benign = masked(study::plot::gnuplot_script(figure_of("x"), "x").gp, false);
  static const std::string benign_empty = masked(study::plot::gnuplot_script(figure_of(""), "x").gp, false);
  std::string stem;
  for (char c : text) stem += c == '/' || c == '\0' ? '_' : c;
  for (const std::string& t : {text, study::gnuplot_enhanced_escape(text)})
    check(masked(study::plot::gnuplot_script(figure_of(t), "x").gp, false) ==
              (t.empty() ? benign_empty : benign),
          "a figure text changed the script's structure");
  check(masked(study::plot::gnuplot_script(figure_of("x"), stem).gp, false) == benign,
        "a file stem changed the script's structure");
}

inline void injected_and_slurm(const std::string& text) {
  static const study::Scenario base = study::load_scenario_text(
      "name: fuzz\nseed: 1\nschedule: {preset: six_position, dwell_s: 2.0, transition_s: 1.0}\n"
      "sensor: {sample_rate_hz: 100}\ncalibration: {methods: [known_pose]}\nmontecarlo: {trials: 2}\n",
      "fuzz_base.yaml");
  static const model::SensorParams params = study::sensor_for_trial(base, 0);
  static const std::string benign_yaml = study::injected_yaml(base, params, Vec3::Zero(), 0);
  study::Scenario sc = base;
  sc.name = text;
  std::string y;
  try {
    y = study::injected_yaml(sc, params, Vec3::Zero(), 0);
    check(valid_utf8(text), "injected.yaml written for a name that is not UTF-8");
  } catch (const Error&) {
    check(!valid_utf8(text), "injected.yaml refused a UTF-8 name");
  }
  if (!y.empty()) {
    check(lines_of(y).size() == lines_of(benign_yaml).size(), "the name added a line to injected.yaml");
    try {
      const YAML::Node n = YAML::Load(y);
      check(n["scenario"].as<std::string>() == text, "the scenario's name does not read back");
      std::set<std::string> keys, benign_keys;
      for (const auto& kv : n) keys.insert(kv.first.as<std::string>());
      for (const auto& kv : YAML::Load(benign_yaml)) benign_keys.insert(kv.first.as<std::string>());
      check(keys == benign_keys, "the name changed the keys of injected.yaml");
    } catch (const YAML::Exception& ex) {
      throw std::logic_error(std::string("injected.yaml does not parse: ") + ex.what());
    }
  }

  const auto study_with = [](const std::string& path, const std::string& set, const std::string& exe) {
    study::SlurmStudy s;
    s.accelbench_exe = exe;
    s.scenario_path = path;
    s.out_dir = "/scratch/study";
    s.shards = 3;
    s.set_overrides = {set};
    return s;
  };
  static const study::SlurmStudy benign = study_with("/data/s.yaml", "name=x", "/opt/accelbench");
  const study::SlurmStudy hostile = study_with("/data/" + text, text, "/opt/" + text);
  try {
    study::validate(hostile);
  } catch (const Error&) {
    return;
  }
  for (int which = 0; which < 3; ++which) {
    const auto script = [&](const study::SlurmStudy& s) {
      return which == 0   ? study::slurm_array_script(s)
             : which == 1 ? study::slurm_merge_script(s)
                          : study::slurm_submit_script(s);
    };
    const std::string h = script(hostile);
    check(masked(h, true) == masked(script(benign), true), "a value changed a Slurm script's structure");
    bool command_seen = false;
    for (const auto& line : lines_of(h)) {
      if (line.rfind("#SBATCH", 0) == 0) check(!command_seen, "an #SBATCH line after a command");
      if (!line.empty() && line.front() != '#') command_seen = true;
    }
  }
}

}  // namespace writers

inline void writers_one(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 8) {
    case 0:
      writers::quote_gnuplot(text);
      break;
    case 1:
      writers::escape_enhanced(text);
      break;
    case 2:
      writers::scalar_yaml(text);
      break;
    case 3:
      writers::name_file(text);
      break;
    case 4:
      writers::comment(text);
      break;
    case 5:
      writers::words(text);
      break;
    case 6:
      writers::plot_script(text);
      break;
    default:
      writers::injected_and_slurm(text);
      break;
  }
}

}  // namespace accelbench::fuzz
