#pragma once
// A hash map in one flat array: open addressing with linear probing, power-of-two capacity, load
// kept at or below 1/2, deletion by backward shift (no tombstones). For the per-point lookups of
// the hot loops (the voxel map's root voxels, the per-frame groupings of terms by plane), where
// std::unordered_map's node per entry costs a cache miss on every find and an allocation on every
// insert. Iteration runs in slot order: deterministic for the same sequence of operations, but
// unrelated to the insertion order. Pointers to values are invalidated by insertions that grow
// the table and by erase (store values behind pointers when they must stay put).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace omnilivo {

template <typename Key, typename Value, typename Hash = std::hash<Key>,
          typename Equal = std::equal_to<Key>>
class FlatHashMap {
 public:
  FlatHashMap() = default;

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Number of slots (memory accounting).
  size_t capacity() const { return slots_.size(); }

  /// Makes room for n entries without growing on the way.
  void reserve(size_t n) {
    size_t capacity = kMinCapacity;
    while (capacity < 2 * n) capacity *= 2;
    if (capacity > slots_.size()) rehash(capacity);
  }

  /// Removes every entry; the slots stay allocated (a scratch table is reused without
  /// allocating).
  void clear() {
    for (Slot& s : slots_) {
      if (!s.used) continue;
      s.used = false;
      s.value = Value();
    }
    size_ = 0;
  }

  Value* find(const Key& key) {
    if (size_ == 0) return nullptr;
    for (size_t i = home(key);; i = next(i)) {
      Slot& s = slots_[i];
      if (!s.used) return nullptr;
      if (Equal()(s.key, key)) return &s.value;
    }
  }
  const Value* find(const Key& key) const { return const_cast<FlatHashMap*>(this)->find(key); }

  /// The value of `key`, inserted as `value` when missing; second is true when inserted.
  std::pair<Value*, bool> emplace(const Key& key, Value value) {
    if (2 * (size_ + 1) > slots_.size()) rehash(slots_.empty() ? kMinCapacity : 2 * slots_.size());
    for (size_t i = home(key);; i = next(i)) {
      Slot& s = slots_[i];
      if (!s.used) {
        s.used = true;
        s.key = key;
        s.value = std::move(value);
        ++size_;
        return {&s.value, true};
      }
      if (Equal()(s.key, key)) return {&s.value, false};
    }
  }

  /// Removes `key`; false when it was not there.
  bool erase(const Key& key) {
    if (size_ == 0) return false;
    size_t hole = home(key);
    for (;; hole = next(hole)) {
      if (!slots_[hole].used) return false;
      if (Equal()(slots_[hole].key, key)) break;
    }
    // Backward shift: every later entry of the run that may move into the hole (its home is not
    // cyclically within (hole, j]) moves there, and its old slot becomes the hole.
    for (size_t j = next(hole);; j = next(j)) {
      Slot& s = slots_[j];
      if (!s.used) break;
      const size_t h = home(s.key);
      const bool home_in_gap = hole <= j ? (hole < h && h <= j) : (hole < h || h <= j);
      if (home_in_gap) continue;
      slots_[hole].key = s.key;
      slots_[hole].value = std::move(s.value);
      hole = j;
    }
    slots_[hole].used = false;
    slots_[hole].value = Value();
    --size_;
    return true;
  }

  /// f(const Key&, Value&) for every entry, in slot order.
  template <typename F>
  void forEach(F&& f) {
    for (Slot& s : slots_) {
      if (s.used) f(static_cast<const Key&>(s.key), s.value);
    }
  }
  template <typename F>
  void forEach(F&& f) const {
    for (const Slot& s : slots_) {
      if (s.used) f(s.key, s.value);
    }
  }

 private:
  static constexpr size_t kMinCapacity = 16;
  struct Slot {
    Key key{};
    Value value{};
    bool used = false;
  };

  size_t home(const Key& key) const {
    // Fibonacci hashing: the high bits of the product, so that weak low bits of Hash still
    // spread over the table.
    const uint64_t h = static_cast<uint64_t>(Hash()(key)) * 0x9E3779B97F4A7C15ULL;
    return static_cast<size_t>(h >> shift_);
  }
  size_t next(size_t i) const { return (i + 1) & (slots_.size() - 1); }

  void rehash(size_t capacity) {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.resize(capacity);
    int bits = 0;
    while ((size_t{1} << bits) < capacity) ++bits;
    shift_ = 64 - bits;
    for (Slot& s : old) {
      if (!s.used) continue;
      size_t i = home(s.key);
      while (slots_[i].used) i = next(i);
      slots_[i].used = true;
      slots_[i].key = s.key;
      slots_[i].value = std::move(s.value);
    }
  }

  std::vector<Slot> slots_;
  size_t size_ = 0;
  int shift_ = 64;
};

}  // namespace omnilivo
