// An ordered map from small non-negative integer ids to values, for ids handed out
// from 0 upwards (a map's landmarks): a vector indexed by id of owned slots, so a
// look-up is one index instead of a tree walk, and iteration visits the ids in
// increasing order, as std::map's does (so code written for std::map gives the same
// results). Erased ids leave an empty slot (8 bytes). The std::map subset the keyframe
// core uses: find, count, at, operator[], emplace, erase, size, empty, clear, begin/end (forward and
// backward). Ids must be in [0, kMaxId): emplace throws std::out_of_range otherwise
// (a file with a wild id cannot make it allocate without bound).
#pragma once

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace inspectmap {

// The ids an IdMap holds: [0, kIdMapMaxId).
inline constexpr int64_t kIdMapMaxId = int64_t{1} << 27;

template <typename T>
class IdMap {
 public:
  using key_type = int64_t;
  using mapped_type = T;
  using value_type = std::pair<const int64_t, T>;
  static constexpr int64_t kMaxId = kIdMapMaxId;

 private:
  using Slots = std::vector<std::unique_ptr<value_type>>;

  template <bool kConst>
  class Iterator {
    using SlotsPtr = std::conditional_t<kConst, const Slots*, Slots*>;

   public:
    using iterator_category = std::bidirectional_iterator_tag;
    using value_type = IdMap::value_type;
    using difference_type = std::ptrdiff_t;
    using reference = std::conditional_t<kConst, const value_type&, value_type&>;
    using pointer = std::conditional_t<kConst, const value_type*, value_type*>;

    Iterator() = default;
    Iterator(SlotsPtr slots, size_t i) : slots_(slots), i_(i) {}
    // iterator -> const_iterator.
    template <bool kOther, typename = std::enable_if_t<kConst && !kOther>>
    Iterator(const Iterator<kOther>& other) : slots_(other.slots_), i_(other.i_) {}

    reference operator*() const { return *(*slots_)[i_]; }
    pointer operator->() const { return (*slots_)[i_].get(); }
    Iterator& operator++() {
      do ++i_;
      while (i_ < slots_->size() && !(*slots_)[i_]);
      return *this;
    }
    Iterator operator++(int) {
      Iterator old = *this;
      ++*this;
      return old;
    }
    Iterator& operator--() {
      do --i_;
      while (!(*slots_)[i_]);
      return *this;
    }
    Iterator operator--(int) {
      Iterator old = *this;
      --*this;
      return old;
    }
    friend bool operator==(const Iterator& a, const Iterator& b) { return a.i_ == b.i_; }
    friend bool operator!=(const Iterator& a, const Iterator& b) { return a.i_ != b.i_; }

   private:
    template <bool>
    friend class Iterator;
    friend class IdMap;
    SlotsPtr slots_ = nullptr;
    size_t i_ = 0;
  };

 public:
  using iterator = Iterator<false>;
  using const_iterator = Iterator<true>;
  using reverse_iterator = std::reverse_iterator<iterator>;
  using const_reverse_iterator = std::reverse_iterator<const_iterator>;

  IdMap() = default;
  IdMap(IdMap&&) noexcept = default;
  IdMap& operator=(IdMap&&) noexcept = default;
  IdMap(const IdMap& other) : size_(other.size_) {
    slots_.resize(other.slots_.size());
    for (size_t i = 0; i < slots_.size(); ++i)
      if (other.slots_[i]) slots_[i] = std::make_unique<value_type>(*other.slots_[i]);
  }
  IdMap& operator=(const IdMap& other) {
    if (this != &other) *this = IdMap(other);
    return *this;
  }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  void clear() {
    slots_.clear();
    size_ = 0;
  }

  iterator begin() { return iterator(&slots_, First()); }
  iterator end() { return iterator(&slots_, slots_.size()); }
  const_iterator begin() const { return const_iterator(&slots_, First()); }
  const_iterator end() const { return const_iterator(&slots_, slots_.size()); }
  reverse_iterator rbegin() { return reverse_iterator(end()); }
  reverse_iterator rend() { return reverse_iterator(begin()); }
  const_reverse_iterator rbegin() const { return const_reverse_iterator(end()); }
  const_reverse_iterator rend() const { return const_reverse_iterator(begin()); }

  iterator find(int64_t id) { return Has(id) ? iterator(&slots_, static_cast<size_t>(id)) : end(); }
  const_iterator find(int64_t id) const {
    return Has(id) ? const_iterator(&slots_, static_cast<size_t>(id)) : end();
  }
  size_t count(int64_t id) const { return Has(id) ? 1 : 0; }
  T& at(int64_t id) {
    if (!Has(id)) throw std::out_of_range("IdMap::at: no id " + std::to_string(id));
    return slots_[static_cast<size_t>(id)]->second;
  }
  const T& at(int64_t id) const {
    if (!Has(id)) throw std::out_of_range("IdMap::at: no id " + std::to_string(id));
    return slots_[static_cast<size_t>(id)]->second;
  }

  // As std::map::operator[]: the value of `id`, default-constructed if absent.
  T& operator[](int64_t id) { return emplace(id).first->second; }
  // As std::map::emplace(id, value): inserts unless `id` is present.
  template <typename... Args>
  std::pair<iterator, bool> emplace(int64_t id, Args&&... args) {
    if (id < 0 || id >= kMaxId)
      throw std::out_of_range("IdMap: id " + std::to_string(id) + " outside [0, 2^27)");
    const auto i = static_cast<size_t>(id);
    if (i >= slots_.size()) slots_.resize(i + 1);
    if (slots_[i]) return {iterator(&slots_, i), false};
    slots_[i] = std::make_unique<value_type>(std::piecewise_construct, std::forward_as_tuple(id),
                                             std::forward_as_tuple(std::forward<Args>(args)...));
    ++size_;
    return {iterator(&slots_, i), true};
  }
  // Returns the iterator after the erased element, as std::map::erase.
  iterator erase(const_iterator it) {
    slots_[it.i_].reset();
    --size_;
    iterator next(&slots_, it.i_);
    ++next;
    return next;
  }
  iterator erase(iterator it) { return erase(const_iterator(it)); }
  size_t erase(int64_t id) {
    if (!Has(id)) return 0;
    slots_[static_cast<size_t>(id)].reset();
    --size_;
    return 1;
  }

 private:
  bool Has(int64_t id) const {
    return id >= 0 && static_cast<uint64_t>(id) < slots_.size() && slots_[static_cast<size_t>(id)];
  }
  size_t First() const {
    size_t i = 0;
    while (i < slots_.size() && !slots_[i]) ++i;
    return i;
  }

  Slots slots_;
  size_t size_ = 0;
};

}  // namespace inspectmap
