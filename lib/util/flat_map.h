// A small ordered map kept as a sorted vector of (key, value) pairs: iteration in key
// order as std::map's, look-ups by binary search over contiguous memory, no node per
// element. For the few entries of a landmark's observations (keyframe -> keypoint),
// iterated far more often than changed. Unlike std::map, inserting or erasing
// invalidates iterators and references to elements after the change: do not hold one
// across a change of the same map.
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

namespace inspectmap {

template <typename K, typename V>
class FlatMap {
 public:
  using value_type = std::pair<K, V>;
  using iterator = typename std::vector<value_type>::iterator;
  using const_iterator = typename std::vector<value_type>::const_iterator;

  size_t size() const { return items_.size(); }
  bool empty() const { return items_.empty(); }
  void clear() { items_.clear(); }
  iterator begin() { return items_.begin(); }
  iterator end() { return items_.end(); }
  const_iterator begin() const { return items_.begin(); }
  const_iterator end() const { return items_.end(); }

  iterator find(const K& key) {
    auto it = LowerBound(key);
    return it != items_.end() && it->first == key ? it : items_.end();
  }
  const_iterator find(const K& key) const {
    auto it = std::lower_bound(items_.begin(), items_.end(), key,
                               [](const value_type& a, const K& k) { return a.first < k; });
    return it != items_.end() && it->first == key ? it : items_.end();
  }
  size_t count(const K& key) const { return find(key) != items_.end() ? 1 : 0; }
  V& operator[](const K& key) {
    auto it = LowerBound(key);
    if (it == items_.end() || it->first != key) it = items_.insert(it, value_type(key, V()));
    return it->second;
  }
  iterator erase(const_iterator it) { return items_.erase(it); }
  size_t erase(const K& key) {
    auto it = find(key);
    if (it == items_.end()) return 0;
    items_.erase(it);
    return 1;
  }

 private:
  iterator LowerBound(const K& key) {
    return std::lower_bound(items_.begin(), items_.end(), key,
                            [](const value_type& a, const K& k) { return a.first < k; });
  }
  std::vector<value_type> items_;
};

}  // namespace inspectmap
