#include "sable/neighbor/contact_history.hpp"

#include <gtest/gtest.h>

namespace sable {
namespace {

TEST(HistoryArchive, FindsStatesByGlobalIdsInAnyInsertionOrder) {
  HistoryArchive a(2);
  const double s1[2] = {1, 2}, s2[2] = {3, 4}, s3[2] = {5, 6};
  a.add({7, 9}, s1);
  a.add({1, 3}, s2);
  a.add({7, 8}, s3);
  a.sort();
  ASSERT_NE(a.find({7, 9}), nullptr);
  EXPECT_EQ(a.find({7, 9})[1], 2.0);
  EXPECT_EQ(a.find({1, 3})[0], 3.0);
  EXPECT_EQ(a.find({7, 8})[0], 5.0);
  EXPECT_EQ(a.find({9, 7}), nullptr);
  EXPECT_EQ(a.find({2, 3}), nullptr);
}

TEST(HistoryArchive, AllZeroStatesAreInactive) {
  const double z[3] = {0, 0, 0}, nz[3] = {0, -1e-300, 0};
  EXPECT_FALSE(is_active(z, 3));
  EXPECT_TRUE(is_active(nz, 3));
}

}  // namespace
}  // namespace sable
