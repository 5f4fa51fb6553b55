// Typed, checked access to a YAML scene tree. Every error names the file, the line, the key path
// and what is allowed; unknown keys get the nearest valid key as a suggestion.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sable/core/error.hpp"
#include "sable/core/range.hpp"
#include "sable/core/vec3.hpp"

namespace sable {

// Edit distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

class YamlNode {
 public:
  YamlNode(YAML::Node node, std::string path, std::shared_ptr<const std::string> file)
      : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)) {}

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  const YAML::Node& raw() const { return node_; }
  int line() const { return node_.Mark().line + 1; }
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  std::size_t size() const { return node_.size(); }

  [[noreturn]] void fail(const std::string& what) const;

  bool has(const std::string& key) const;
  YamlNode child(const std::string& key) const;     // required
  std::optional<YamlNode> find(const std::string& key) const;
  YamlNode at(std::size_t k) const;                  // sequence element
  std::vector<std::string> keys() const;
  // Fails on any key not in `allowed`, suggesting the nearest allowed one.
  void allow_keys(std::initializer_list<const char*> allowed) const;
  void allow_keys(const std::vector<std::string>& allowed) const;
  void expect_map() const;
  void expect_sequence() const;

  // Scalars of this node.
  double as_number(const Range& range = Range::any()) const;
  std::int64_t as_integer(std::int64_t lo, std::int64_t hi) const;
  std::string as_string() const;
  bool as_bool() const;
  Vec3 as_vec3() const;

  // Keyed helpers: required (no default) or optional (with default).
  double number(const std::string& key, const Range& range) const { return child(key).as_number(range); }
  double number(const std::string& key, double fallback, const Range& range) const;
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const;
  std::string string(const std::string& key) const { return child(key).as_string(); }
  std::string string(const std::string& key, const std::string& fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  Vec3 vec3(const std::string& key) const { return child(key).as_vec3(); }
  Vec3 vec3(const std::string& key, const Vec3& fallback) const;

 private:
  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const std::string> file_;
};

// The most steps one phase of a run (a stage, the shear, an equilibrium) may take: 1e12 steps are
// weeks at 1e6 steps a second, and a count past it would overflow the clocks that budget it.
inline constexpr double kMostPhaseSteps = 1e12;
// Fails at n unless 0 <= steps <= kMostPhaseSteps (NaN fails): "<how> = <steps> steps; at most
// 1e12 steps<advice>".
void refuse_endless_phase(const YamlNode& n, double steps, const std::string& how, const std::string& advice = "");

// Parses YAML text; syntax errors become InputError with file and line.
YAML::Node parse_yaml(const std::string& text, const std::string& file);

// Applies a `key.path=value` override to a tree. A key absent from the file is added (and
// mappings on its way); returns whether it was. Lists are never extended: an index must exist.
bool apply_override(YAML::Node& root, const std::string& assignment, const std::string& file);

}  // namespace sable
