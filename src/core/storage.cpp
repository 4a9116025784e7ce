#include "core/storage.hpp"

#include <algorithm>
#include <stdexcept>

namespace sinter {

void FlatKeySet::rehash(std::size_t length) {
  std::vector<std::uint64_t> old;
  old.swap(slot_);
  slot_.assign(length, kEmpty);
  shift_ = 64;
  for (std::size_t l = length; l > 1; l >>= 1) --shift_;
  for (std::uint64_t k : old)
    if (k != kEmpty) {
      std::size_t p = home(k);
      while (slot_[p] != kEmpty) p = (p + 1) & mask();
      slot_[p] = k;
    }
}

void FlatKeySet::reserve(std::size_t n) {
  std::size_t length = slot_.empty() ? 16 : slot_.size();
  while (10 * n > 7 * length) length *= 2;
  if (length != slot_.size()) rehash(length);
}

void FlatKeySet::insert(std::uint64_t k) {
  if (k == kEmpty) throw std::invalid_argument("FlatKeySet: the key ~0 is reserved");
  reserve(size_ + 1);
  std::size_t p = home(k);
  for (; slot_[p] != kEmpty; p = (p + 1) & mask())
    if (slot_[p] == k) return;
  slot_[p] = k;
  ++size_;
}

void FlatKeySet::erase(std::uint64_t k) {
  if (slot_.empty()) return;
  std::size_t hole = home(k);
  for (;; hole = (hole + 1) & mask()) {
    if (slot_[hole] == kEmpty) return;
    if (slot_[hole] == k) break;
  }
  // Close the hole: a later key of the same run moves back into it unless its home lies
  // (cyclically) after the hole and at or before the key's own slot.
  for (std::size_t q = (hole + 1) & mask(); slot_[q] != kEmpty; q = (q + 1) & mask()) {
    const std::size_t h = home(slot_[q]);
    const bool stays = hole <= q ? (h > hole && h <= q) : (h > hole || h <= q);
    if (stays) continue;
    slot_[hole] = slot_[q];
    hole = q;
  }
  slot_[hole] = kEmpty;
  --size_;
}

void FlatKeySet::clear() {
  std::fill(slot_.begin(), slot_.end(), kEmpty);
  size_ = 0;
}

}  // namespace sinter
