// DenseIdSet: a set of integer ids for de-duplicating in one pass (landmark or keyframe ids, handed
// out from 0 upwards): a bit table for ids in [0, limit), a std::set for any other id,
// so it is exact for every id. insert() answers as std::set::insert().second does, so
// code that keeps the first occurrence gives the same order as with a std::set; a
// look-up is one bit instead of a tree walk. limit is capped at 2^26 (8 MB of bits).
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace inspectmap {

class DenseIdSet {
 public:
  explicit DenseIdSet(int64_t limit)
      : limit_(std::clamp<int64_t>(limit, 0, int64_t{1} << 26)),
        bits_(static_cast<size_t>((limit_ + 63) / 64), 0) {}

  // True if `id` was not in the set (it is now).
  bool insert(int64_t id) {
    if (id < 0 || id >= limit_) return others_.insert(id).second;
    uint64_t& word = bits_[static_cast<size_t>(id >> 6)];
    const uint64_t bit = uint64_t{1} << (id & 63);
    if (word & bit) return false;
    word |= bit;
    return true;
  }
  bool contains(int64_t id) const {
    if (id < 0 || id >= limit_) return others_.count(id) > 0;
    return (bits_[static_cast<size_t>(id >> 6)] >> (id & 63)) & 1;
  }

 private:
  int64_t limit_;
  std::vector<uint64_t> bits_;
  std::set<int64_t> others_;
};

// DenseIdCounts: occurrences per integer id (the same table / std::map split): Add(id),
// then ById() lists (id, count) for every id added, in increasing id order.
class DenseIdCounts {
 public:
  explicit DenseIdCounts(int64_t limit)
      : limit_(std::clamp<int64_t>(limit, 0, int64_t{1} << 26)), count_(static_cast<size_t>(limit_), 0) {}

  void Add(int64_t id) {
    if (id < 0 || id >= limit_) {
      ++others_[id];
    } else if (count_[static_cast<size_t>(id)]++ == 0) {
      touched_.push_back(id);
    }
  }
  std::vector<std::pair<int64_t, int>> ById() const {
    std::vector<int64_t> ids = touched_;
    std::sort(ids.begin(), ids.end());
    std::vector<std::pair<int64_t, int>> out;
    out.reserve(ids.size() + others_.size());
    auto other = others_.begin();
    for (; other != others_.end() && other->first < 0; ++other) out.emplace_back(*other);
    for (int64_t id : ids) out.emplace_back(id, count_[static_cast<size_t>(id)]);
    for (; other != others_.end(); ++other) out.emplace_back(*other);
    return out;
  }

 private:
  int64_t limit_;
  std::vector<int> count_;
  std::vector<int64_t> touched_;  // ids in the table, in first-seen order
  std::map<int64_t, int> others_;
};

}  // namespace inspectmap
