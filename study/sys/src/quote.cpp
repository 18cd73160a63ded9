#include "accelbench/study/sys/quote.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>

#include "accelbench/model/types.hpp"

namespace accelbench::study {

namespace {

// The code point of the UTF-8 sequence at text[i] and its length; length 0 when the bytes there
// are not a valid, shortest-form sequence of a Unicode scalar value (no surrogates, <= U+10FFFF).
struct CodePoint {
  std::uint32_t value = 0;
  std::size_t length = 0;
};

CodePoint decode_utf8(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b0 = byte(i);
  if (b0 < 0x80) return {b0, 1};
  std::size_t n = 0;
  std::uint32_t cp = 0, min = 0;
  if ((b0 & 0xE0) == 0xC0) {
    n = 2, cp = b0 & 0x1F, min = 0x80;
  } else if ((b0 & 0xF0) == 0xE0) {
    n = 3, cp = b0 & 0x0F, min = 0x800;
  } else if ((b0 & 0xF8) == 0xF0) {
    n = 4, cp = b0 & 0x07, min = 0x10000;
  } else {
    return {};
  }
  if (i + n > text.size()) return {};
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return {};
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return {};
  return {cp, n};
}

bool is_control(unsigned char c) { return c < 0x20 || c == 0x7F; }

// Code points that end a line for some reader (YAML 1.1, terminals) or control one.
bool is_c1_or_separator(std::uint32_t cp) {
  return (cp >= 0x80 && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029;
}

bool is_safe_file_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-';
}

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

bool is_lower_hex(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); }

}  // namespace

std::string shell_quote(std::string_view text) {
  std::string q = "'";
  for (char c : text) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  q += '\'';
  return q;
}

std::vector<std::string> split_command_words(std::string_view command) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  const auto fail = [&](std::size_t at, const std::string& what) {
    throw Error(fmt::format("command '{}': {} at offset {}", printable(command), what, at));
  };
  const auto shell_syntax = [&](std::size_t at, char c, const char* where) {
    fail(at, fmt::format("'{}' {}: this is shell syntax, and the command runs without a shell (quote it "
                         "to pass it literally, or put the pipeline in a script the command names)",
                         c, where));
  };
  for (std::size_t i = 0; i < command.size(); ++i) {
    const char c = command[i];
    if (c == '\0') fail(i, "NUL byte");
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      if (in_word) words.push_back(std::move(word));
      word.clear();
      in_word = false;
      continue;
    }
    in_word = true;
    if (c == '\'') {
      const std::size_t close = command.find('\'', i + 1);
      if (close == std::string_view::npos) fail(i, "unclosed single quote");
      const std::string_view inside = command.substr(i + 1, close - i - 1);
      if (inside.find('\0') != std::string_view::npos) fail(i + 1 + inside.find('\0'), "NUL byte");
      word.append(inside);
      i = close;
    } else if (c == '"') {
      std::size_t k = i + 1;
      for (;; ++k) {
        if (k >= command.size()) fail(i, "unclosed double quote");
        const char d = command[k];
        if (d == '"') break;
        if (d == '\0') fail(k, "NUL byte");
        if (d == '$' || d == '`') shell_syntax(k, d, "inside double quotes");
        if (d == '\\' && k + 1 < command.size() && (command[k + 1] == '"' || command[k + 1] == '\\')) ++k;
        word += command[k];
      }
      i = k;
    } else if (c == '\\') {
      if (i + 1 >= command.size()) fail(i, "trailing backslash");
      if (command[i + 1] == '\0') fail(i + 1, "NUL byte");
      word += command[++i];
    } else if (c == '|' || c == '&' || c == ';' || c == '<' || c == '>' || c == '(' || c == ')' || c == '$' ||
               c == '`') {
      shell_syntax(i, c, "unquoted");
    } else {
      word += c;
    }
  }
  if (in_word) words.push_back(std::move(word));
  return words;
}

std::string gnuplot_quote(std::string_view text) {
  bool plain = true;
  for (std::size_t i = 0; i < text.size() && plain;) {
    const CodePoint cp = decode_utf8(text, i);
    if (cp.length == 0 ||
        (cp.length == 1 && (is_control(static_cast<unsigned char>(text[i])) || text[i] == '\'')))
      plain = false;
    i += cp.length == 0 ? 1 : cp.length;
  }
  std::string q;
  if (plain) {
    q += '\'';
    q.append(text);
    q += '\'';
    return q;
  }
  q = "\"";
  for (std::size_t i = 0; i < text.size();) {
    const CodePoint cp = decode_utf8(text, i);
    const auto b = static_cast<unsigned char>(text[i]);
    if (cp.length > 1) {
      q.append(text.substr(i, cp.length));
      i += cp.length;
      continue;
    }
    ++i;
    // Octal with a leading 0 reads exactly 4 digits: "\0001" then a digit is never one number.
    if (b == '\0') continue;
    if (b == '\\')
      q += "\\\\";
    else if (b == '"')
      q += "\\\"";
    else if (b == '\n')
      q += "\\n";
    else if (b == '\t')
      q += "\\t";
    else if (b == '\r')
      q += "\\r";
    else if (b == '`' || cp.length == 0 || is_control(b))
      q += fmt::format("\\0{:03o}", b);
    else
      q += static_cast<char>(b);
  }
  return q + "\"";
}

std::string gnuplot_enhanced_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '^' || c == '_' || c == '@' || c == '&' || c == '~' || c == '{' || c == '}' || c == '\\')
      out += '\\';
    out += c;
  }
  return out;
}

std::string yaml_scalar(std::string_view text) {
  static const std::vector<std::string_view> kResolved = {"y",   "n",    "yes",   "no",  "on",
                                                          "off", "true", "false", "null"};
  bool plain = !text.empty() && text.size() <= 1024;
  for (std::size_t i = 0; i < text.size() && plain; ++i) {
    const char c = text[i];
    const bool letter = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
    plain = letter || (i > 0 && ((c >= '0' && c <= '9') || c == '.' || c == '-'));
  }
  if (plain) {
    std::string lower(text);
    for (char& c : lower)
      if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    for (std::string_view w : kResolved)
      if (lower == w) plain = false;
  }
  if (plain) return std::string(text);
  std::string q = "\"";
  for (std::size_t i = 0; i < text.size();) {
    const CodePoint cp = decode_utf8(text, i);
    if (cp.length == 0)
      throw Error(
          fmt::format("'{}' is not valid UTF-8 (byte 0x{:02X} at offset {}): a YAML file holds Unicode "
                      "text only",
                      printable(text), static_cast<unsigned char>(text[i]), i));
    const std::uint32_t v = cp.value;
    if (v == '\\')
      q += "\\\\";
    else if (v == '"')
      q += "\\\"";
    else if (v == 0)
      q += "\\0";
    else if (v == '\t')
      q += "\\t";
    else if (v == '\n')
      q += "\\n";
    else if (v == '\r')
      q += "\\r";
    else if (v < 0x20 || v == 0x7F)
      q += fmt::format("\\x{:02X}", v);
    else if (is_c1_or_separator(v) || v == 0xFEFF || v == 0xFFFE || v == 0xFFFF)
      q += fmt::format("\\u{:04X}", v);
    else
      q.append(text.substr(i, cp.length));
    i += cp.length;
  }
  return q + "\"";
}

std::string comment_text(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const CodePoint cp = decode_utf8(text, i);
    if (cp.length == 0) {
      out += '?';
      ++i;
      continue;
    }
    if ((cp.length == 1 && is_control(static_cast<unsigned char>(text[i]))) || is_c1_or_separator(cp.value))
      out += ' ';
    else
      out.append(text.substr(i, cp.length));
    i += cp.length;
  }
  while (!out.empty() && out.back() == '\\') out.pop_back();
  return out;
}

std::string file_name_component(std::string_view text) {
  constexpr std::size_t kMax = 120, kTag = 9;  // the tag: '-' and 8 hex digits
  const auto hashed_form = [&](std::string_view t) {
    return t.size() >= kTag && t[t.size() - kTag] == '-' &&
           std::all_of(t.end() - 8, t.end(), [](char c) { return is_lower_hex(c); });
  };
  bool safe = !text.empty() && text.size() <= kMax && text[0] != '.' && text[0] != '-' && !hashed_form(text);
  for (char c : text) safe = safe && is_safe_file_char(c);
  if (safe) return std::string(text);
  std::string base;
  for (char c : text.substr(0, kMax - kTag)) base += is_safe_file_char(c) ? c : '_';
  if (base.empty()) base.push_back('_');
  if (base[0] == '.' || base[0] == '-') base[0] = '_';
  return base + fmt::format("-{:08x}", static_cast<std::uint32_t>(fnv1a64(text) ^ (fnv1a64(text) >> 32)));
}

std::string csv_field(std::string_view text) {
  std::string s;
  if (!text.empty() && std::string_view("=+-@\t\r'").find(text.front()) != std::string_view::npos) s = "'";
  s += text;
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + "\"";
}

std::string csv_text(std::string_view field) {
  if (!field.empty() && field.front() == '\'') field.remove_prefix(1);
  return std::string(field);
}

std::string printable(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const CodePoint cp = decode_utf8(text, i);
    const auto b = static_cast<unsigned char>(text[i]);
    if (cp.length > 1 && !is_c1_or_separator(cp.value)) {
      out.append(text.substr(i, cp.length));
      i += cp.length;
      continue;
    }
    if (cp.length > 1) {  // a C1 control or line separator: every byte shown
      for (std::size_t k = 0; k < cp.length; ++k)
        out += fmt::format("\\x{:02X}", static_cast<unsigned char>(text[i + k]));
      i += cp.length;
      continue;
    }
    ++i;
    if (b == '\\')
      out += "\\\\";
    else if (b == '\n')
      out += "\\n";
    else if (b == '\t')
      out += "\\t";
    else if (b == '\r')
      out += "\\r";
    else if (cp.length == 0 || is_control(b))
      out += fmt::format("\\x{:02X}", b);
    else
      out += static_cast<char>(b);
  }
  return out;
}

}  // namespace accelbench::study
