// The bad-value catalogue through the executable. Every numeric key docs/scene-reference.md lists,
// on tests/data/two_stages.yaml (or scenes/casagrande.yaml for the direct_shear section; a key the
// scene holds as a mapping or list stands for each number in it, a vector's first component for
// the vector), is set to NaN, +inf, -inf, 0, -1 and 1e300 with --set, and `sable check` run on
// each. A non-finite value must be refused with exit code 2 and a message naming the key; the
// finite ones may be accepted (0), refused (2) or found unstable (3), but never crash (4, 5, or a
// signal), never hang (30 s, `timeout`), and a refusal says where. A number of either scene that
// the reference does not list fails too, so that the catalogue covers every number the scenes
// use. The runs go four at a time: each is mostly MPI's start-up.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/run_sable.hpp"

namespace {

const std::string kScene = std::string(SABLE_SOURCE_DIR) + "/tests/data/two_stages.yaml";

bool is_number(const YAML::Node& n) {
  if (!n.IsScalar()) return false;
  try {
    std::size_t used = 0;
    (void)std::stod(n.Scalar(), &used);
    return used == n.Scalar().size();
  } catch (const std::exception&) {
    return false;
  }
}

// The dotted --set paths of the numbers of a tree; of a list of numbers, the first only.
void numeric_paths(const YAML::Node& n, const std::string& path, std::vector<std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) numeric_paths(kv.second, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar(), out);
  } else if (n.IsSequence()) {
    const bool vector = n.size() > 0 && std::all_of(n.begin(), n.end(), [](const YAML::Node& e) { return is_number(e); });
    for (std::size_t k = 0; k < (vector ? 1 : n.size()); ++k) numeric_paths(n[k], path + "." + std::to_string(k), out);
  } else if (is_number(n)) {
    out.push_back(path);
  }
}

struct Row {
  std::string scene, path, value;
  sable::test::Outcome outcome;
};

// Runs `sable check SCENE --set PATH=VALUE` for every row, four at a time, and checks each outcome.
// Returns the number refused.
int run_catalogue(std::vector<Row>& rows) {
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 4; ++w)
    workers.emplace_back([&] {
      for (std::size_t k; (k = next.fetch_add(1)) < rows.size();)
        rows[k].outcome = sable::test::run_sable_within(30, "check " + rows[k].scene + " --set " + rows[k].path + "=" + rows[k].value);
    });
  for (auto& w : workers) w.join();
  int refused = 0;
  for (const Row& r : rows) {
    SCOPED_TRACE(r.scene + ": " + r.path + "=" + r.value);
    const int code = r.outcome.code;
    const std::string& out = r.outcome.output;
    const std::string leaf = r.path.substr(r.path.find_last_of('.') + 1);
    if (r.value == "nan" || r.value == "inf" || r.value == "-inf") {
      EXPECT_EQ(code, 2) << out;
      EXPECT_NE(out.find("not finite"), std::string::npos) << out;
      EXPECT_NE(out.find(leaf), std::string::npos) << "the message names the key: " << out;
    } else {
      EXPECT_TRUE(code == 0 || code == 2 || code == 3) << "exit " << code << ": " << out;
      if (code == 2) {
        EXPECT_NE(out.find("sable: error: "), std::string::npos) << out;
        const std::string file = r.scene.substr(r.scene.find_last_of('/') + 1);
        EXPECT_TRUE(out.find(leaf) != std::string::npos || out.find(file) != std::string::npos)
            << "a refusal names the key or the file: " << out;
      }
    }
    if (code == 2) ++refused;
  }
  return refused;
}

std::vector<Row> bad_values_of(const std::string& scene, const std::vector<std::string>& paths) {
  std::vector<Row> rows;
  for (const auto& p : paths)
    for (const char* v : {"nan", "inf", "-inf", "0", "-1", "1e300"}) rows.push_back({scene, p, v, {}});
  return rows;
}

// A documented key: its dotted name in its section and whether the reference gives it a numeric range.
struct DocumentedKey {
  std::string section, key;
  bool numeric;
};

// The keys of docs/scene-reference.md's tables, with their section (the `## ` heading's first
// backquoted word, "" for the top level).
std::vector<DocumentedKey> documented_keys() {
  std::ifstream in(std::string(SABLE_SOURCE_DIR) + "/docs/scene-reference.md");
  std::vector<DocumentedKey> keys;
  std::string section, line;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      const auto a = line.find('`'), b = line.find_first_of(".`[", a + 1);
      section = a == std::string::npos ? "" : line.substr(a + 1, b - a - 1);
      if (line.find("Series columns") != std::string::npos) break;
      continue;
    }
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream row(line.substr(1));
    for (std::string c; std::getline(row, c, '|');) cells.push_back(c);
    if (cells.size() < 5) continue;
    std::string allowed = cells[4];
    allowed.erase(0, allowed.find_first_not_of(' '));
    bool numeric = false;
    for (const char* start : {"[", "(", ">", "<", "≥", "≤"}) numeric = numeric || allowed.rfind(start, 0) == 0;
    // The first cell may name several keys: `domain.min`, `domain.max`.
    for (std::size_t a = cells[0].find('`'); a != std::string::npos; a = cells[0].find('`', cells[0].find('`', a + 1) + 1)) {
      const auto b = cells[0].find('`', a + 1);
      keys.push_back({section, cells[0].substr(a + 1, b - a - 1), numeric});
    }
  }
  return keys;
}

// Where a section's keys sit in a scene: the first entry of a list, the first material.
std::string section_prefix(const std::string& section, const YAML::Node& scene) {
  if (section.empty()) return "";
  if (section == "materials") return "materials." + scene["materials"].begin()->first.Scalar() + ".";
  if (section == "particles") return "particles.0.generate.";
  if (section == "interactions" || section == "walls" || section == "stages") return section + ".0.";
  return section + ".";
}

YAML::Node at_path(const YAML::Node& root, const std::string& path) {
  YAML::Node n = YAML::Clone(root);
  std::stringstream s(path);
  for (std::string part; std::getline(s, part, '.');) {
    if (!n.IsDefined() || n.IsNull() || n.IsScalar()) return YAML::Node(YAML::NodeType::Undefined);
    n = n.IsSequence() ? n[std::stoul(part)] : n[part];
  }
  return n;
}

TEST(BadValueCatalogue, EveryNumericKeyOfTheSceneReferenceSetToBadValuesIsRefusedOrRunsNeverCrashes) {
  const std::string shear = std::string(SABLE_SOURCE_DIR) + "/scenes/casagrande.yaml";
  const YAML::Node two = YAML::LoadFile(kScene), box = YAML::LoadFile(shear);
  const auto keys = documented_keys();
  ASSERT_GT(keys.size(), 80u) << "the reference's keys";
  std::vector<Row> rows;
  std::set<std::string> seen;
  std::size_t numbers = 0;
  for (const auto& k : keys) {
    const bool in_box = k.section == "direct_shear";
    const std::string& scene = in_box ? shear : kScene;
    const YAML::Node& tree = in_box ? box : two;
    const std::string path = section_prefix(k.section, tree) + k.key;
    std::vector<std::string> paths;
    const YAML::Node n = at_path(tree, path);
    if (n.IsDefined() && (n.IsMap() || n.IsSequence())) numeric_paths(n, path, paths);
    else if (k.numeric) paths.push_back(path);
    for (const auto& p : paths)
      if (seen.insert(scene + p).second) {
        ++numbers;
        for (auto& r : bad_values_of(scene, {p})) rows.push_back(std::move(r));
      }
  }
  ASSERT_GT(numbers, 60u) << "numeric keys found";
  const int refused = run_catalogue(rows);
  std::printf("[catalogue] %zu rows over %zu documented numeric keys, %d refused\n", rows.size(), numbers, refused);
}

TEST(BadValueCatalogue, EveryNumberOfTheShippedScenesIsADocumentedKey) {
  std::set<std::string> documented, sections;
  for (const auto& k : documented_keys()) {
    documented.insert(k.section + "|" + k.key);
    sections.insert(k.section);
  }
  for (const std::string& scene : {kScene, std::string(SABLE_SOURCE_DIR) + "/scenes/casagrande.yaml"}) {
    std::vector<std::string> paths;
    numeric_paths(YAML::LoadFile(scene), "", paths);
    for (const auto& p : paths) {
      std::vector<std::string> parts;
      std::stringstream s(p);
      for (std::string part; std::getline(s, part, '.');) parts.push_back(part);
      // The section, then the key in it: list indices, a material's name and `generate` skipped.
      std::size_t q = 0;
      std::string section;
      if (sections.count(parts[0])) section = parts[q++];
      if (section == "materials") ++q;
      bool found = false;
      std::string key;
      for (; q < parts.size() && !found; ++q) {
        if (std::isdigit(static_cast<unsigned char>(parts[q][0])) || parts[q] == "generate") continue;
        key = key.empty() ? parts[q] : key + "." + parts[q];
        found = documented.count(section + "|" + key) > 0;
      }
      EXPECT_TRUE(found) << scene << ": " << p << " is not in docs/scene-reference.md";
    }
  }
}

}  // namespace
