#pragma once
/// Storage of the large per-contact and per-particle arrays: growth by an eighth instead of the
/// standard library's doubling, and a compact set of 64-bit keys.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sinter {

/// The capacity to reserve when storage for n entries must grow: n + n/8 (+16), not the doubling of
/// std::vector. The per-contact arrays of a large sample hold millions of entries and gain a few per
/// step; a doubled capacity would be up to half of them unused (still amortized O(1) per entry).
inline std::size_t grown_capacity(std::size_t n) { return n + n / 8 + 16; }

/// Resizes v to n entries, growing its storage to grown_capacity(n) when it must grow.
template <class Vector>
void resize_growing(Vector& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(grown_capacity(n));
  v.resize(n);
}

/// Appends x to v, growing its storage to grown_capacity when it is full.
template <class Vector, class T>
void push_back_growing(Vector& v, T&& x) {
  if (v.size() == v.capacity()) v.reserve(grown_capacity(v.size()));
  v.push_back(static_cast<T&&>(x));
}

/// A set of 64-bit keys in one open-addressing table (linear probing, at most 70 % full): about
/// 16 bytes per key against 40–50 for std::unordered_set's nodes and buckets. The key ~0 is reserved.
class FlatKeySet {
 public:
  bool contains(std::uint64_t k) const {
    if (slot_.empty()) return false;
    for (std::size_t p = home(k);; p = (p + 1) & mask()) {
      if (slot_[p] == k) return true;
      if (slot_[p] == kEmpty) return false;
    }
  }
  /// Inserts k (no effect if present).
  void insert(std::uint64_t k);
  /// Removes k (no effect if absent); backward-shift deletion, so the table keeps no tombstones.
  void erase(std::uint64_t k);
  /// Empties the set, keeping its table.
  void clear();
  /// Makes room for n keys without a rehash.
  void reserve(std::size_t n);
  std::size_t size() const { return size_; }
  /// Bytes of the table (for memory accounts).
  std::size_t bytes() const { return slot_.capacity() * sizeof(std::uint64_t); }

  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);

 private:
  std::vector<std::uint64_t> slot_;  // power-of-two length, kEmpty where free
  std::size_t size_ = 0;
  int shift_ = 64;                   // 64 − log2(table length)
  std::size_t mask() const { return slot_.size() - 1; }
  std::size_t home(std::uint64_t k) const { return std::size_t((k * 0x9E3779B97F4A7C15ull) >> shift_); }
  void rehash(std::size_t length);
};

}  // namespace sinter
