// Ordered prefetching: the items 0..count-1 of a sequence are produced on background
// threads, at most `depth` ahead of the consumer, and handed out strictly in order. The
// consumer gets exactly what a plain loop `for k: produce(k)` would give it, whatever
// the thread timing, so results stay byte-identical with and without it (issue 23:
// images read, decoded and described ahead of the tracker on the other core).
//
//   OrderedPrefetch<Frame> frames(n, 4, [&](int64_t k) { return Load(k); });
//   for (int64_t k = 0; k < n; ++k) Frame f = frames.Next();  // rethrows Load(k)'s error
//
// `produce` runs on the worker threads, so it must not touch state the consumer
// changes, and with more than one worker it runs for several items at once; an
// exception it throws is kept with its item and rethrown by Next() for that item only
// (the sequence goes on). depth 0 runs `produce` inside Next() on the caller's thread
// (no thread at all). The destructor stops the workers after their current items.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace inspectmap {

// The process-wide prefetch depth the run loops use: `inspectmap --prefetch N` or
// INSPECTMAP_PREFETCH=N (0 = read on the tracker's thread). Outputs do not depend on it.
inline constexpr int kDefaultPrefetchDepth = 4;
inline std::atomic<int>& PrefetchDepth() {
  static std::atomic<int> depth{kDefaultPrefetchDepth};
  return depth;
}

template <typename T>
class OrderedPrefetch {
 public:
  // count: number of items; depth: items produced ahead of the consumer (0: none);
  // workers: threads producing them (items k and k+1 at once with 2).
  OrderedPrefetch(int64_t count, int depth, std::function<T(int64_t)> produce, int workers = 1)
      : count_(count), depth_(depth < 0 ? 0 : depth), produce_(std::move(produce)) {
    if (depth_ == 0 || count_ <= 0) return;
    const int n = std::max(1, std::min(workers, depth_));
    for (int i = 0; i < n; ++i) workers_.emplace_back([this] { Work(); });
  }
  OrderedPrefetch(const OrderedPrefetch&) = delete;
  OrderedPrefetch& operator=(const OrderedPrefetch&) = delete;
  ~OrderedPrefetch() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    for (std::thread& w : workers_) w.join();
  }

  // Items not yet taken by Next().
  int64_t remaining() const { return count_ - next_; }

  // The next item in order. Rethrows the exception its production threw. Calling it
  // after the last item is a programming error (std::out_of_range).
  T Next() {
    if (next_ >= count_) throw std::out_of_range("OrderedPrefetch::Next past the end");
    if (depth_ == 0) return produce_(next_++);
    Item item;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return ready_.count(next_) > 0; });
      auto it = ready_.find(next_);
      item = std::move(it->second);
      ready_.erase(it);
      ++next_;
    }
    changed_.notify_all();
    if (item.error) std::rethrow_exception(item.error);
    return std::move(*item.value);
  }

 private:
  struct Item {
    std::optional<T> value;
    std::exception_ptr error;
  };

  void Work() {
    for (;;) {
      int64_t k;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return stop_ || claimed_ >= count_ || claimed_ - next_ < depth_; });
        if (stop_ || claimed_ >= count_) return;
        k = claimed_++;
      }
      Item item;
      try {
        item.value.emplace(produce_(k));
      } catch (...) {
        item.error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ready_.emplace(k, std::move(item));
      }
      changed_.notify_all();
    }
  }

  const int64_t count_;
  const int depth_;
  const std::function<T(int64_t)> produce_;
  std::mutex mutex_;
  std::condition_variable changed_;  // an item is ready, taken, or the end is asked
  std::map<int64_t, Item> ready_;    // produced, not yet taken
  int64_t next_ = 0;                 // the consumer's next item (written under mutex_)
  int64_t claimed_ = 0;              // the next item a worker takes
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace inspectmap
