#include "accelbench/study/scenario/key_path.hpp"

#include <cctype>
#include <cstdlib>

#include "accelbench/model/types.hpp"
#include "apply_override.hpp"
#include "schema.hpp"

namespace accelbench::study {

std::string key_path_string(const std::vector<KeyPathElement>& elements) {
  std::string s;
  for (const auto& e : elements) {
    if (e.is_index()) {
      // appended piecewise: GCC 12 misreports "[" + to_string + "]" here (-Wrestrict, PR 105651)
      s += '[';
      s += std::to_string(e.index);
      s += ']';
    } else {
      if (!s.empty()) s += ".";
      s += e.key;
    }
  }
  return s;
}

SetOverride parse_set_override(std::string_view expression) {
  SetOverride out;
  out.expression = std::string(expression);
  const auto fail = [&](std::size_t pos, const std::string& what) -> void {
    throw Error(
        "--set '" + out.expression + "': " + what + " at character " + std::to_string(pos + 1) +
        " (expected key.path=value, keys [A-Za-z_][A-Za-z0-9_]* joined by '.', optional [N] indices)");
  };
  const std::size_t eq = expression.find('=');
  if (eq == std::string_view::npos) fail(expression.size(), "no '='");
  const std::string_view lhs = expression.substr(0, eq);
  out.value_text = std::string(expression.substr(eq + 1));
  if (lhs.empty()) fail(0, "empty key path");
  std::size_t i = 0;
  bool need_key = true;
  while (i < lhs.size()) {
    const char c = lhs[i];
    if (need_key) {
      if (!(std::isalpha(static_cast<unsigned char>(c)) || c == '_'))
        fail(i, std::string("unexpected '") + c + "'");
      std::size_t j = i;
      while (j < lhs.size() && (std::isalnum(static_cast<unsigned char>(lhs[j])) || lhs[j] == '_')) ++j;
      out.elements.push_back({std::string(lhs.substr(i, j - i)), 0});
      i = j;
      need_key = false;
    } else if (c == '.') {
      ++i;
      need_key = true;
      if (i == lhs.size()) fail(i, "key missing after '.'");
    } else if (c == '[') {
      std::size_t j = i + 1;
      std::size_t value = 0;
      if (j >= lhs.size() || !std::isdigit(static_cast<unsigned char>(lhs[j])))
        fail(j, "index expected after '['");
      while (j < lhs.size() && std::isdigit(static_cast<unsigned char>(lhs[j]))) {
        if (value > 1'000'000) fail(j, "index too large");
        value = value * 10 + static_cast<std::size_t>(lhs[j] - '0');
        ++j;
      }
      if (j >= lhs.size() || lhs[j] != ']') fail(j, "']' expected");
      out.elements.push_back({std::string(), value});
      i = j + 1;
    } else {
      fail(i, std::string("unexpected '") + c + "'");
    }
  }
  if (need_key) fail(lhs.size(), "key missing");
  if (out.elements.front().is_index()) fail(0, "path starts with an index");
  out.path = key_path_string(out.elements);
  return out;
}

void apply_override(YAML::Node root, const SetOverride& o) {
  YAML::Node value;
  try {
    value = YAML::Load(o.value_text);
  } catch (const YAML::Exception& e) {
    throw Error("--set '" + o.expression + "': the value is not valid YAML: " + e.msg);
  }
  if (!value.IsDefined() || value.IsNull())
    throw Error("--set '" + o.expression + "': missing value after '='");
  YAML::Node cur = root;
  std::vector<KeyPathElement> done;
  for (std::size_t i = 0; i < o.elements.size(); ++i) {
    const auto& e = o.elements[i];
    const bool last = i + 1 == o.elements.size();
    const std::string here = key_path_string(done);
    if (!e.is_index()) {
      if (!(cur.IsMap() || cur.IsNull() || !cur.IsDefined()))
        throw Error("--set '" + o.expression + "': '" + here + "' is " + schema::scalar_text(cur) +
                    ", not a map, so it has no key '" + e.key + "'");
      if (last) {
        cur[e.key] = value;
      } else {
        YAML::Node next = cur[e.key];
        if (!next.IsDefined() || next.IsNull()) {
          cur[e.key] =
              YAML::Node(o.elements[i + 1].is_index() ? YAML::NodeType::Sequence : YAML::NodeType::Map);
          next = cur[e.key];
        }
        cur.reset(next);
      }
    } else {
      const auto numeric = [](const std::string& t) {
        char* end = nullptr;
        std::strtod(t.c_str(), &end);
        return !t.empty() && end == t.c_str() + t.size();
      };
      if (cur.IsScalar() && e.index < 3 && numeric(cur.Scalar())) {
        // a per-axis scalar is widened to [v, v, v] so one axis can be set
        const std::string s = cur.Scalar();
        YAML::Node seq(YAML::NodeType::Sequence);
        for (int k = 0; k < 3; ++k) seq.push_back(s);
        cur = seq;  // assigns in place (cur refers to the map entry)
      }
      if (!cur.IsSequence())
        throw Error("--set '" + o.expression + "': '" + here + "' is " + schema::scalar_text(cur) +
                    ", not a list");
      if (e.index >= cur.size())
        throw Error("--set '" + o.expression + "': index " + std::to_string(e.index) + " out of range, '" +
                    here + "' has " + std::to_string(cur.size()) + " elements");
      if (last) {
        cur[e.index] = value;
      } else {
        YAML::Node next = cur[e.index];
        cur.reset(next);
      }
    }
    done.push_back(e);
  }
}

}  // namespace accelbench::study
