// The laws' parameter schemas against docs/scene-reference.md: each parameter's row is in the
// reference cell for cell, each row of its `interactions[]` table is a parameter, and the texts a
// schema shows are its values (the default is the pair record's initializer, the allowed text the
// range the reader enforces).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "sable/laws/law_registry.hpp"

namespace sable {
namespace {

std::vector<std::string> reference_lines() {
  std::ifstream in(std::string(SABLE_SOURCE_DIR) + "/docs/scene-reference.md");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string row_of(const LawParameter& p) {
  std::string row = "| `";
  for (const std::string_view cell : {p.key, p.meaning, p.unit, p.default_text, p.allowed_text, p.source}) {
    row.append(cell);
    row.append(cell == p.key ? "` | " : " | ");
  }
  row.pop_back();
  return row;
}

// A number as the reference writes it: 0.5, 1e6, 0.6e6, 2/7, π/2, ∞.
double number_of(const std::string& text) {
  if (text == "∞") return std::numeric_limits<double>::infinity();
  if (text == "π/2") return std::numbers::pi / 2;
  const auto slash = text.find('/');
  if (slash != std::string::npos) return std::stod(text.substr(0, slash)) / std::stod(text.substr(slash + 1));
  std::size_t used = 0;
  const double v = std::stod(text, &used);
  EXPECT_EQ(used, text.size()) << text;
  return v;
}

// "(0, 1]" → Range{0, 1, open, closed}.
Range range_of(const std::string& text) {
  const auto comma = text.find(", ");
  EXPECT_NE(comma, std::string::npos) << text;
  EXPECT_TRUE(text.front() == '(' || text.front() == '[') << text;
  EXPECT_TRUE(text.back() == ')' || text.back() == ']') << text;
  return {number_of(text.substr(1, comma - 1)), number_of(text.substr(comma + 2, text.size() - comma - 3)),
          text.front() == '(', text.back() == ')'};
}

TEST(LawParameters, EveryParameterOfEveryLawHasItsRowInTheSceneReference) {
  const auto lines = reference_lines();
  ASSERT_GE(law_parameters().size(), 12u);
  for (const LawParameter& p : law_parameters())
    EXPECT_NE(std::find(lines.begin(), lines.end(), row_of(p)), lines.end())
        << "docs/scene-reference.md, interactions[], lacks the row\n" << row_of(p);
}

TEST(LawParameters, EveryRowOfTheInteractionsTableIsALawParameterOrTheMaterials) {
  bool in_table = false;
  int rows = 0;
  for (const std::string& l : reference_lines()) {
    if (l.rfind("## ", 0) == 0) in_table = l == "## `interactions[]`";
    if (!in_table || l.rfind("| `", 0) != 0) continue;
    const std::string key = l.substr(3, l.find('`', 3) - 3);
    ++rows;
    if (key == "materials") continue;
    const auto& all = law_parameters();
    EXPECT_NE(std::find_if(all.begin(), all.end(), [&](const LawParameter& p) { return p.key == key; }), all.end())
        << "'" << key << "' is documented for interactions but no law reads it";
  }
  EXPECT_EQ(rows, static_cast<int>(law_parameters().size()) + 1);
}

TEST(LawParameters, TheTextsASchemaShowsAreItsDefaultAndItsRange) {
  const PairProperties defaults;
  for (const LawParameter& p : law_parameters()) {
    SCOPED_TRACE(std::string(p.key));
    const std::string shown(p.default_text), allowed(p.allowed_text);
    if (p.number) {
      EXPECT_EQ(p.flag, nullptr);
      EXPECT_DOUBLE_EQ(number_of(shown), defaults.*p.number);
      EXPECT_TRUE(range_of(allowed) == p.range) << allowed << " against " << p.range.describe();
      EXPECT_TRUE(p.range.contains(defaults.*p.number) || defaults.*p.number == 0.0) << "the default is allowed";
    } else {
      ASSERT_NE(p.flag, nullptr);
      if (p.word_true.empty()) {
        EXPECT_EQ(allowed, "bool");
        EXPECT_EQ(shown, defaults.*p.flag ? "true" : "false");
      } else {
        std::string words(p.word_false);
        words.append(", ").append(p.word_true);
        EXPECT_EQ(allowed, words);
        std::string word(defaults.*p.flag ? p.word_true : p.word_false);
        word.insert(word.begin(), '`');
        word.push_back('`');
        EXPECT_EQ(shown, word);
      }
    }
  }
}

TEST(LawParameters, ACohesionParameterBelongsToACohesionLawAlone) {
  for (const LawParameter& c : cohesion_law_parameters()) {
    SCOPED_TRACE(std::string(c.key));
    const auto& all = law_parameters();
    EXPECT_NE(std::find_if(all.begin(), all.end(), [&](const LawParameter& p) { return p.key == c.key; }), all.end());
  }
  EXPECT_EQ(cohesion_law_parameters().size(), 6u);  // capillary 4, linear and constant share 2
}

}  // namespace
}  // namespace sable
