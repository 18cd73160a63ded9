#pragma once
// Hostile text for the escaping tests: strings that would run a command, end a line, break a
// quote or leave a directory in some interpreter, and seeded random byte strings. Every string
// that would run a command creates the canary file, so a test asserts the canary is absent.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace accelbench::test {

struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string& name) {
    path = std::filesystem::temp_directory_path() / ("accelbench-" + name + "-XXXXXX");
    std::string t = path.string();
    path = ::mkdtemp(t.data());
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};

/// Strings for every interpreter the bench writes to; canary is the file a successful
/// injection would create (an absolute path without quotes).
inline std::vector<std::string> hostile_strings(const std::string& canary) {
  const std::string touch = "touch " + canary;
  return {"plain",
          "",
          "it's",
          "\"double\"",
          "back\\slash",
          "trailing\\",
          "new\nline",
          "\nsystem(\"" + touch + "\")\n",
          "x\nsystem('" + touch + "')",
          "'; system('" + touch + "'); '",
          "\"; system(\"" + touch + "\"); \"",
          "`" + touch + "`",
          "tab\t`" + touch + "`",
          "$(" + touch + ")",
          "${IFS}; " + touch + " #",
          "a\\\n" + touch,
          "\r\n" + touch,
          "cr\rlf\r\n",
          "tab\tx",
          "@macro @png_term",
          "^_@&~{}\\ markup",
          "{/Symbol a}",
          "../../etc/passwd",
          "..",
          ".",
          "-rf",
          "#comment",
          "%a %j %%",
          "key: value",
          "- item",
          "[flow, seq]",
          "{a: b}",
          "&anchor *alias !tag",
          "true",
          "null",
          "~",
          "0x1F",
          "1e3",
          " leading and trailing ",
          std::string("nul\0byte", 8),
          "\x01\x02\x1b[31m\x7f",
          "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80",
          "\xc2\x85nel\xe2\x80\xa8ls\xe2\x80\xa9ps\xef\xbb\xbf\xef\xbf\xbe",
          "bad\xff\xfeutf8",
          "\xc0\xaf overlong",
          "\xed\xa0\x80 surrogate",
          "truncated \xe2\x82"};
}

inline bool valid_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::size_t n = b < 0x80             ? 1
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

/// count random byte strings (seeded), biased towards the bytes interpreters care about.
inline std::vector<std::string> random_byte_strings(std::size_t count, std::uint32_t seed) {
  static const std::string special = "'\"\\`$(){}[]@^_&~;|<>#%*?!\n\r\t\x01\x7f\x80\xff\xc3\xa9\xe2 -./:=,";
  std::mt19937 rng(seed);
  std::vector<std::string> out;
  for (std::size_t k = 0; k < count; ++k) {
    std::string s;
    const std::size_t n = rng() % 24;
    for (std::size_t i = 0; i < n; ++i)
      s += rng() % 2 ? special[rng() % special.size()] : static_cast<char>(rng() % 256);
    out.push_back(s);
  }
  return out;
}

/// count random valid UTF-8 strings over all of Unicode (controls, C1, separators, BOM,
/// noncharacters and astral planes included; no surrogates).
inline std::vector<std::string> random_utf8_strings(std::size_t count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const auto encode = [](std::uint32_t cp, std::string& s) {
    if (cp < 0x80) {
      s += static_cast<char>(cp);
    } else if (cp < 0x800) {
      s += static_cast<char>(0xC0 | (cp >> 6));
      s += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      s += static_cast<char>(0xE0 | (cp >> 12));
      s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      s += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      s += static_cast<char>(0xF0 | (cp >> 18));
      s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      s += static_cast<char>(0x80 | (cp & 0x3F));
    }
  };
  static const std::uint32_t picks[] = {0x0,    0x9,    0xA,    0xD,    0x1B,     0x22,   0x27,
                                        0x5C,   0x7F,   0x85,   0x9F,   0xA0,     0x2028, 0x2029,
                                        0xFEFF, 0xFFFE, 0xFFFF, 0xFFFD, 0x10FFFF, 0x1F600};
  std::vector<std::string> out;
  for (std::size_t k = 0; k < count; ++k) {
    std::string s;
    const std::size_t n = rng() % 16;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t cp;
      switch (rng() % 4) {
        case 0:
          cp = picks[rng() % (sizeof picks / sizeof picks[0])];
          break;
        case 1:
          cp = rng() % 0x80;
          break;
        case 2:
          cp = rng() % 0x10000;
          break;
        default:
          cp = rng() % 0x110000;
          break;
      }
      if (cp >= 0xD800 && cp <= 0xDFFF) cp = 0xE000;
      encode(cp, s);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace accelbench::test
