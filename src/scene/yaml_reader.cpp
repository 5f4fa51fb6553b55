#include "sable/scene/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace sable {

namespace {

// A value as a message quotes it: at most 80 characters.
std::string quoted(const std::string& text) {
  constexpr std::size_t kMost = 80;
  return text.size() <= kMost ? text : text.substr(0, kMost) + "... (" + std::to_string(text.size()) + " characters)";
}

}  // namespace

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0u : 1u)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

void YamlNode::fail(const std::string& what) const {
  std::ostringstream m;
  m << *file_;
  if (node_.IsDefined() && node_.Mark().line >= 0) m << ":" << line();
  m << ": key '" << (path_.empty() ? "<root>" : path_) << "': " << what;
  throw InputError(m.str());
}

bool YamlNode::has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

std::optional<YamlNode> YamlNode::find(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return YamlNode(node_[key], path_.empty() ? key : path_ + "." + key, file_);
}

YamlNode YamlNode::child(const std::string& key) const {
  expect_map();
  auto c = find(key);
  if (!c) fail("missing required key '" + key + "'");
  return *c;
}

YamlNode YamlNode::at(std::size_t k) const {
  return YamlNode(node_[k], path_ + "." + std::to_string(k), file_);
}

std::vector<std::string> YamlNode::keys() const {
  std::vector<std::string> k;
  if (!node_.IsMap()) return k;
  for (const auto& kv : node_) k.push_back(kv.first.Scalar());
  return k;
}

void YamlNode::expect_map() const {
  if (!node_.IsMap()) fail("expected a mapping of keys to values");
}

void YamlNode::expect_sequence() const {
  if (!node_.IsSequence()) fail("expected a list");
}

void YamlNode::allow_keys(std::initializer_list<const char*> allowed) const {
  allow_keys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlNode::allow_keys(const std::vector<std::string>& list) const {
  expect_map();
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) YamlNode(kv.first, path_, file_).fail("a key must be a plain word, not a list or a mapping");
    const auto key = kv.first.Scalar();
    if (std::find(list.begin(), list.end(), key) == list.end()) {
      std::string all;
      for (const auto& a : list) all += (all.empty() ? "" : ", ") + a;
      YamlNode(kv.first, path_.empty() ? key : path_ + "." + key, file_)
          .fail("unknown key; did you mean '" + nearest(key, list) + "'? (allowed: " + all + ")");
    }
  }
}

double YamlNode::as_number(const Range& range) const {
  if (node_.IsNull()) fail("expected a number, got an empty value");
  if (!node_.IsScalar()) fail("expected a number, got " + std::string(node_.IsSequence() ? "a list" : "a mapping"));
  double v = 0.0;
  const auto text = node_.Scalar();
  try {
    std::size_t used = 0;
    v = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
  } catch (const std::out_of_range&) {
    fail("value " + quoted(text) + " is beyond a double's range; allowed " + range.describe());
  } catch (const std::exception&) {
    fail("expected a number, got '" + quoted(text) + "'");
  }
  if (!std::isfinite(v)) fail("value " + quoted(text) + " is not finite; allowed " + range.describe());
  if (!range.contains(v)) fail("value " + quoted(text) + " is out of range; allowed " + range.describe());
  return v;
}

void refuse_endless_phase(const YamlNode& n, double steps, const std::string& how, const std::string& advice) {
  if (steps >= 0.0 && steps <= kMostPhaseSteps) return;
  char count[32];
  std::snprintf(count, sizeof count, "%.3g", steps);
  n.fail(how + " = " + count + " steps; at most 1e12 steps" + advice);
}

std::int64_t YamlNode::as_integer(std::int64_t lo, std::int64_t hi) const {
  const double v = as_number();
  if (v != std::floor(v)) fail("expected a whole number, got " + quoted(node_.Scalar()));
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi))
    fail("value " + quoted(node_.Scalar()) + " is out of range; allowed [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<std::int64_t>(v);
}

std::string YamlNode::as_string() const {
  if (node_.IsNull()) fail("expected a text value, got an empty value");
  if (!node_.IsScalar()) fail("expected a text value");
  return node_.Scalar();
}

bool YamlNode::as_bool() const {
  const auto s = as_string();
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  fail("expected true or false, got '" + quoted(s) + "'");
}

Vec3 YamlNode::as_vec3() const {
  if (!node_.IsSequence() || node_.size() != 3) fail("expected a list of 3 numbers [x, y, z]");
  return {at(0).as_number(), at(1).as_number(), at(2).as_number()};
}

double YamlNode::number(const std::string& key, double fallback, const Range& range) const {
  return has(key) ? child(key).as_number(range) : fallback;
}

std::int64_t YamlNode::integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const {
  return has(key) ? child(key).as_integer(lo, hi) : fallback;
}

std::string YamlNode::string(const std::string& key, const std::string& fallback) const {
  return has(key) ? child(key).as_string() : fallback;
}

bool YamlNode::boolean(const std::string& key, bool fallback) const {
  return has(key) ? child(key).as_bool() : fallback;
}

Vec3 YamlNode::vec3(const std::string& key, const Vec3& fallback) const {
  return has(key) ? child(key).as_vec3() : fallback;
}

namespace {

// YAML forbids a key twice in one mapping, but yaml-cpp keeps both and reads the first: refused,
// naming both lines, so that a second value is never silently ignored.
void refuse_duplicate_keys(const YAML::Node& n, const std::string& file, const std::string& path) {
  if (n.IsSequence()) {
    for (std::size_t k = 0; k < n.size(); ++k) refuse_duplicate_keys(n[k], file, path + "." + std::to_string(k));
    return;
  }
  if (!n.IsMap()) return;
  std::vector<std::pair<std::string, int>> seen;
  for (const auto& kv : n) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    const int line = kv.first.Mark().line + 1;
    const std::string at = path.empty() ? key : path + "." + key;
    for (const auto& [other, first_line] : seen)
      if (other == key && kv.first.IsScalar())
        throw InputError(file + ":" + std::to_string(line) + ": " + quoted(at) + ": key given twice (lines " +
                         std::to_string(first_line) + " and " + std::to_string(line) + ")");
    seen.emplace_back(key, line);
    refuse_duplicate_keys(kv.second, file, at);
  }
}

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  try {
    YAML::Node n = YAML::Load(text);
    if (!n.IsMap()) throw InputError(file + ": a scene file must be a mapping of keys (name, domain, materials, ...)");
    refuse_duplicate_keys(n, file, "");
    return n;
  } catch (const YAML::Exception& e) {
    throw InputError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": YAML syntax error: " + e.msg);
  }
}

namespace {

YAML::Node parse_value(const std::string& value, const std::string& path) {
  try {
    return YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + path + "=" + value + ": not a YAML value: " + e.msg);
  }
}

}  // namespace

bool apply_override(YAML::Node& root, const std::string& assignment, const std::string& file) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set '" + assignment + "': expected key.path=value");
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  if (path.front() == '.' || path.back() == '.' || path.find("..") != std::string::npos)
    throw InputError("--set " + path + ": an empty key (two dots, or a dot at an end)");
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  YAML::Node node = root;
  std::string walked;
  bool added = false;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const bool last = k + 1 == parts.size();
    const std::string& key = parts[k];
    if (node.IsSequence()) {
      std::size_t idx = 0;
      try {
        idx = std::stoul(key);
      } catch (const std::exception&) {
        throw InputError("--set " + path + ": '" + walked + "' in " + file + " is a list; expected an index, got '" + key + "'");
      }
      if (idx >= node.size())
        throw InputError("--set " + path + ": '" + walked + "' in " + file + " has " + std::to_string(node.size()) +
                         " entries; index " + key + " does not exist");
      if (last) {
        node[idx] = parse_value(value, path);
        return added;
      }
      node.reset(node[idx]);
    } else if (node.IsMap()) {
      // A key the file leaves at its default is added (a mapping on the way); the scene's reader
      // then checks it like any key of the file, so that a misspelt one is refused by name.
      if (!node[key].IsDefined()) {
        added = true;
        if (!last) node[key] = YAML::Node(YAML::NodeType::Map);
      }
      if (last) {
        node[key] = parse_value(value, path);
        return added;
      }
      node.reset(node[key]);
    } else {
      throw InputError("--set " + path + ": '" + walked + "' in " + file + " is a value, not a mapping or list");
    }
    walked = walked.empty() ? key : walked + "." + key;
  }
  return added;  // not reached: a path has at least one part, and the last one returns
}

}  // namespace sable
