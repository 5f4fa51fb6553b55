// One parameter a law reads from a scene's interactions entries: its key, meaning, unit, default,
// allowed values and the source of the default, in the one place a law declares them (its
// `parameters`). The scene reader reads every law's parameters from this schema
// (law_parameters(), laws/law_registry.hpp); docs/scene-reference.md's `interactions[]` rows are
// checked against it, cell by cell (tests/laws/law_parameter_test.cpp). The value lives in the
// PairProperties member the parameter names, whose initializer is the default that
// `default_text` shows.
#pragma once

#include <string_view>

#include "sable/core/range.hpp"
#include "sable/laws/pair_properties.hpp"

namespace sable {

struct LawParameter {
  std::string_view key;
  std::string_view meaning;
  std::string_view unit;          // SI; "–" for a pure number
  std::string_view default_text;  // as the reference shows it
  std::string_view allowed_text;  // as the reference shows it: the range, "bool", or the two words
  std::string_view source;        // of the default or of typical values
  // A number in `range` ...
  double PairProperties::*number = nullptr;
  Range range{};
  // ... or a flag: a YAML bool, or one of two words (false, true) when they are given.
  bool PairProperties::*flag = nullptr;
  std::string_view word_false{}, word_true{};
};

}  // namespace sable
