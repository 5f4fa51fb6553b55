// The bad-value catalogue through the executable: every number of tests/data/two_stages.yaml (a
// vector's first component standing for the vector) set to NaN, +inf, -inf, 0, -1 and 1e300 with
// --set, and `sable check` run on each. A non-finite value must be refused with exit code 2 and a
// message naming the key; the finite ones may be accepted (0), refused (2) or found unstable (3),
// but never crash (4, 5, or a signal), never hang (30 s, `timeout`), and a refusal says where.
// The runs go four at a time: each is mostly MPI's start-up.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <fstream>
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
  std::string path, value;
  sable::test::Outcome outcome;
};

TEST(BadValueCatalogue, EveryNumberOfASceneSetToNonFiniteZeroNegativeOrHugeIsRefusedOrRunsNeverCrashes) {
  std::vector<std::string> paths;
  numeric_paths(YAML::LoadFile(kScene), "", paths);
  ASSERT_GT(paths.size(), 30u) << "the scene's numbers";
  std::vector<Row> rows;
  for (const auto& p : paths)
    for (const char* v : {"nan", "inf", "-inf", "0", "-1", "1e300"}) rows.push_back({p, v, {}});
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 4; ++w)
    workers.emplace_back([&] {
      for (std::size_t k; (k = next.fetch_add(1)) < rows.size();)
        rows[k].outcome = sable::test::run_sable_within(30, "check " + kScene + " --set " + rows[k].path + "=" + rows[k].value);
    });
  for (auto& w : workers) w.join();
  int refused = 0;
  for (const Row& r : rows) {
    SCOPED_TRACE(r.path + "=" + r.value);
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
      }
    }
    if (code == 2) ++refused;
  }
  std::printf("[catalogue] %zu rows over %zu numbers, %d refused\n", rows.size(), paths.size(), refused);
}

}  // namespace
