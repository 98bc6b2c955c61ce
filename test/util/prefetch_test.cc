#include "util/prefetch.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace inspectmap {
namespace {

// Items come out in order and equal to a plain loop's, for every depth, even when the
// producer's time per item varies (the worker races ahead, then waits).
// With several workers, later items finish first (the slow ones sleep); still in order.
TEST(OrderedPrefetch, GivesTheSequenceInOrderForEveryDepthAndWorkerCount) {
  for (int workers : {1, 2, 3})
    for (int depth : {0, 1, 2, 7}) {
      OrderedPrefetch<std::string> p(
          50, depth,
          [](int64_t k) {
            if (k % 7 == 3) std::this_thread::sleep_for(std::chrono::milliseconds(2));
            return "item " + std::to_string(k * k);
          },
          workers);
      for (int64_t k = 0; k < 50; ++k) {
        EXPECT_EQ(p.remaining(), 50 - k);
        EXPECT_EQ(p.Next(), "item " + std::to_string(k * k)) << "depth " << depth << " workers " << workers;
      }
      EXPECT_EQ(p.remaining(), 0);
      EXPECT_THROW(p.Next(), std::out_of_range);
    }
}

// An error belongs to its item: Next() rethrows it there, the items after it still come.
TEST(OrderedPrefetch, RethrowsAnItemsErrorAtThatItemOnly) {
  for (int depth : {0, 3}) {
    OrderedPrefetch<int> p(
        6, depth,
        [](int64_t k) {
          if (k == 2 || k == 4) throw std::runtime_error("bad item " + std::to_string(k));
          return static_cast<int>(k) * 10;
        },
        2);
    std::vector<std::string> got;
    for (int k = 0; k < 6; ++k) {
      try {
        got.push_back(std::to_string(p.Next()));
      } catch (const std::runtime_error& e) {
        got.push_back(e.what());
      }
    }
    EXPECT_EQ(got, (std::vector<std::string>{"0", "10", "bad item 2", "30", "bad item 4", "50"})) << depth;
  }
}

// The worker stays at most `depth` items ahead of the consumer (a bound on memory).
TEST(OrderedPrefetch, StaysAtMostDepthAhead) {
  for (int workers : {1, 2}) {
    std::atomic<int64_t> produced{0};
    // Waits (up to 10 s, for a loaded machine) until `n` are made, then a little more to
    // see that no further one is.
    auto settle_at = [&](int64_t n) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (produced.load() < n && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
      return produced.load();
    };
    OrderedPrefetch<int64_t> p(
        100, 3,
        [&](int64_t k) {
          produced.fetch_add(1);
          return k;
        },
        workers);
    EXPECT_EQ(settle_at(3), 3) << workers;
    EXPECT_EQ(p.Next(), 0);
    EXPECT_EQ(settle_at(4), 4) << workers;  // one taken, one more made
    EXPECT_EQ(p.Next(), 1);
    EXPECT_EQ(p.Next(), 2);
    EXPECT_EQ(settle_at(6), 6) << workers;
  }
}

// Leaving early (an error in the consumer's loop) stops and joins the worker.
TEST(OrderedPrefetch, StopsWhenLeftEarly) {
  std::atomic<int64_t> produced{0};
  {
    OrderedPrefetch<int64_t> p(1000000, 4, [&](int64_t k) {
      produced.fetch_add(1);
      return k;
    });
    EXPECT_EQ(p.Next(), 0);
    EXPECT_EQ(p.Next(), 1);
  }
  EXPECT_LT(produced.load(), 10);
  // An empty sequence starts no worker and has nothing to give.
  OrderedPrefetch<int> empty(0, 4, [](int64_t) -> int { throw std::logic_error("never called"); });
  EXPECT_EQ(empty.remaining(), 0);
  EXPECT_THROW(empty.Next(), std::out_of_range);
}

}  // namespace
}  // namespace inspectmap
