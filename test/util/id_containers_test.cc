// IdMap, DenseIdSet and DenseIdCounts against std::map and std::set on the same operations.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <string>

#include "util/dense_id_set.h"
#include "util/id_map.h"

namespace inspectmap {
namespace {

template <typename A, typename B>
void ExpectSameContents(const A& a, const B& b) {
  ASSERT_EQ(a.size(), b.size());
  auto ia = a.begin();
  for (const auto& [id, v] : b) {
    ASSERT_NE(ia, a.end());
    EXPECT_EQ(ia->first, id);
    EXPECT_EQ(ia->second, v);
    ++ia;
  }
  EXPECT_EQ(ia, a.end());
}

TEST(IdMap, BehavesAsStdMapOnRandomOperations) {
  std::mt19937 rng(7);
  IdMap<std::string> m;
  std::map<int64_t, std::string> ref;
  for (int step = 0; step < 20000; ++step) {
    const int64_t id = static_cast<int64_t>(rng() % 500);
    switch (rng() % 5) {
      case 0:
      case 1: {
        const auto a = m.emplace(id, std::to_string(step));
        const auto b = ref.emplace(id, std::to_string(step));
        EXPECT_EQ(a.second, b.second);
        EXPECT_EQ(a.first->second, b.first->second);
        break;
      }
      case 2:
        EXPECT_EQ(m.erase(id), ref.erase(id));
        break;
      case 3: {
        auto a = m.find(id);
        auto b = ref.find(id);
        ASSERT_EQ(a == m.end(), b == ref.end());
        if (b != ref.end()) {
          // erase(iterator) returns the next element, as std::map's.
          auto na = m.erase(a);
          auto nb = ref.erase(b);
          ASSERT_EQ(na == m.end(), nb == ref.end());
          if (nb != ref.end()) EXPECT_EQ(na->first, nb->first);
        }
        break;
      }
      default:
        EXPECT_EQ(m.count(id), ref.count(id));
        m[id] += "x";
        ref[id] += "x";
    }
  }
  ExpectSameContents(m, ref);
  ASSERT_FALSE(ref.empty());
  EXPECT_EQ(m.rbegin()->first, ref.rbegin()->first);
  // Backwards iteration visits the same ids.
  auto rb = ref.rbegin();
  for (auto it = m.rbegin(); it != m.rend(); ++it, ++rb) EXPECT_EQ(it->first, rb->first);
  // A copy is deep.
  IdMap<std::string> copy = m;
  copy.begin()->second = "changed";
  EXPECT_NE(m.begin()->second, "changed");
  ExpectSameContents(m, ref);
}

TEST(IdMap, RejectsIdsOutsideItsRange) {
  IdMap<int> m;
  EXPECT_THROW(m.emplace(-1, 1), std::out_of_range);
  EXPECT_THROW(m.emplace(IdMap<int>::kMaxId, 1), std::out_of_range);
  EXPECT_THROW(m.at(3), std::out_of_range);
  EXPECT_EQ(m.find(-5), m.end());
  EXPECT_EQ(m.count(int64_t{1} << 40), 0u);
  EXPECT_TRUE(m.empty());
  EXPECT_EQ(m.begin(), m.end());
}

TEST(DenseIdSet, BehavesAsStdSetForEveryId) {
  std::mt19937 rng(3);
  DenseIdSet s(100);
  std::set<int64_t> ref;
  for (int step = 0; step < 5000; ++step) {
    // Ids inside and outside the table, negative ones included.
    const int64_t id = static_cast<int64_t>(rng() % 300) - 50;
    EXPECT_EQ(s.insert(id), ref.insert(id).second) << id;
    const int64_t probe = static_cast<int64_t>(rng() % 300) - 50;
    EXPECT_EQ(s.contains(probe), ref.count(probe) > 0) << probe;
  }
}

TEST(DenseIdCounts, CountsAsStdMapInIdOrder) {
  std::mt19937 rng(5);
  DenseIdCounts counts(100);
  std::map<int64_t, int> ref;
  for (int step = 0; step < 5000; ++step) {
    const int64_t id = static_cast<int64_t>(rng() % 300) - 50;  // inside and outside the table
    counts.Add(id);
    ++ref[id];
  }
  const std::vector<std::pair<int64_t, int>> got = counts.ById();
  ASSERT_EQ(got.size(), ref.size());
  auto r = ref.begin();
  for (const auto& [id, n] : got) {
    EXPECT_EQ(id, r->first);
    EXPECT_EQ(n, r->second);
    ++r;
  }
  EXPECT_TRUE(DenseIdCounts(10).ById().empty());
}

}  // namespace
}  // namespace inspectmap
