#pragma once
/// The law of every material pair, for any contact law: one reference law for all pairs,
/// optionally replaced for given pairs. A particle–plane contact uses its particle's material with itself.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/error.hpp"

namespace sinter {

/// Per material-pair table of laws of type Law (contact_law.hpp); lookups are inline, no virtual call.
template <class Law>
class LawTable {
 public:
  using Params = typename Law::Params;
  /// One law for every pair.
  explicit LawTable(const Law& reference) : reference_(reference) {}
  /// Replaces the law of the material pair (a, b) (either order) by one with parameters p.
  void set_pair(int a, int b, const Params& p) {
    SINTER_VERIFY(a >= 0 && b >= 0, InputError, "contact law: material index must be >= 0");
    const int need = std::max(a, b) + 1;
    if (need > n_) {
      std::vector<int> grown(std::size_t(need) * std::size_t(need), -1);
      for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j) grown[std::size_t(i) * need + j] = table_[std::size_t(i) * n_ + j];
      table_ = std::move(grown);
      n_ = need;
    }
    overrides_.emplace_back(p);
    const int k = int(overrides_.size()) - 1;
    table_[std::size_t(a) * n_ + b] = k;
    table_[std::size_t(b) * n_ + a] = k;
  }
  /// The law of a pair of materials.
  const Law& of(int a, int b) const {
    if (table_.empty()) return reference_;
    const std::size_t n = std::size_t(n_);
    if (a < 0 || b < 0 || a >= n_ || b >= n_) return reference_;
    const int k = table_[std::size_t(a) * n + std::size_t(b)];
    return k < 0 ? reference_ : overrides_[std::size_t(k)];
  }
  const Law& reference() const { return reference_; }
  bool uniform() const { return overrides_.empty(); }
  /// True if pred(law) holds for the reference law or any override.
  template <class Pred>
  bool any(Pred&& pred) const {
    return pred(reference_) || std::any_of(overrides_.begin(), overrides_.end(), pred);
  }

 private:
  Law reference_;
  std::vector<Law> overrides_;
  std::vector<int> table_;  // n_ × n_ indices into overrides_, −1 = reference
  int n_ = 0;
};

}  // namespace sinter
