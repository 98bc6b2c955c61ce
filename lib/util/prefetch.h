// Ordered prefetching: the items 0..count-1 of a sequence are produced on one
// background thread, at most `depth` ahead of the consumer, and handed out strictly in
// order. The consumer gets exactly what a plain loop `for k: produce(k)` would give it,
// whatever the thread timing, so results stay byte-identical with and without it
// (issue 23: images read and decoded ahead of the tracker on the other core).
//
//   OrderedPrefetch<Frame> frames(n, 4, [&](int64_t k) { return Load(k); });
//   for (int64_t k = 0; k < n; ++k) Frame f = frames.Next();  // rethrows Load(k)'s error
//
// `produce` runs on the worker thread, so it must not touch state the consumer changes;
// an exception it throws is kept with its item and rethrown by Next() for that item
// only (the sequence goes on). depth 0 runs `produce` inside Next() on the caller's
// thread (no thread at all). The destructor stops the worker after its current item.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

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
  // count: number of items; depth: items produced ahead of the consumer (0: none).
  OrderedPrefetch(int64_t count, int depth, std::function<T(int64_t)> produce)
      : count_(count), depth_(depth < 0 ? 0 : depth), produce_(std::move(produce)) {
    if (depth_ > 0 && count_ > 0) worker_ = std::thread([this] { Work(); });
  }
  OrderedPrefetch(const OrderedPrefetch&) = delete;
  OrderedPrefetch& operator=(const OrderedPrefetch&) = delete;
  ~OrderedPrefetch() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    room_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  // Items not yet taken by Next().
  int64_t remaining() const { return count_ - next_; }

  // The next item in order. Rethrows the exception its production threw. Calling it
  // after the last item is a programming error (std::out_of_range).
  T Next() {
    if (next_ >= count_) throw std::out_of_range("OrderedPrefetch::Next past the end");
    const int64_t k = next_++;
    if (depth_ == 0) return produce_(k);
    Item item;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready_.wait(lock, [this] { return !queue_.empty(); });
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    room_.notify_one();
    if (item.error) std::rethrow_exception(item.error);
    return std::move(*item.value);
  }

 private:
  struct Item {
    std::optional<T> value;
    std::exception_ptr error;
  };

  void Work() {
    for (int64_t k = 0; k < count_; ++k) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        room_.wait(lock, [this] { return stop_ || static_cast<int>(queue_.size()) < depth_; });
        if (stop_) return;
      }
      Item item;
      try {
        item.value.emplace(produce_(k));
      } catch (...) {
        item.error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(std::move(item));
      }
      ready_.notify_one();
    }
  }

  const int64_t count_;
  const int depth_;
  const std::function<T(int64_t)> produce_;
  int64_t next_ = 0;  // consumer side only
  std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::deque<Item> queue_;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace inspectmap
