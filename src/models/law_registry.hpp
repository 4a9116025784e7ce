#pragma once
/// The registry of the sintering contact laws: one row per law (keyword, what it models, a factory
/// that checks the parameters and builds the law's per-pair table), and SinteringLaws, the table of
/// the law a run selected. A stepper visits the table once per loop over the contacts, so the loop
/// is compiled for the law (inline, no virtual call per contact).
/// The laws of the other stages (elastic bond and Hertz contact in reduction, the compaction
/// repulsion of packing) are contact laws too (contact_law.hpp) but are fixed by their stage.
#include <string>
#include <variant>
#include <vector>

#include "models/frenkel_law.hpp"
#include "models/law_table.hpp"
#include "models/sintering_law.hpp"

namespace sinter {

/// The per-pair table of any registered sintering law (one alternative per registry row).
using SinteringLawTable = std::variant<LawTable<SinteringLaw>, LawTable<FrenkelLaw>>;

/// One registered sintering law.
struct SinteringLawRow {
  const char* keyword;  ///< the case file's [sintering] law = "..."
  const char* summary;  ///< one line: what it models
  /// The law's table with every pair on the reference parameters p (checked by the law).
  SinteringLawTable (*make)(const SinteringParams& p);
};

/// Every registered sintering law, the default first.
const std::vector<SinteringLawRow>& sintering_law_registry();
/// The keywords of the registry, in its order (for the case file's choice of `law`).
std::vector<std::string> sintering_law_keywords();
/// The row of a keyword; throws InputError listing the keywords when there is none.
const SinteringLawRow& find_sintering_law(const std::string& keyword);

/// The sintering law of every material pair: the law named by the reference parameters' keyword,
/// on the reference set for all pairs, optionally replaced for given pairs (docs/physics.md §4: per-pair γs, Δb, η).
/// Normalized time (E5) always uses the reference set.
class SinteringLaws {
 public:
  /// The law reference.params().law for every pair (also the implicit conversion used by
  /// single-material callers).
  SinteringLaws(const SinteringLaw& reference)  // NOLINT(google-explicit-constructor)
      : SinteringLaws(reference.params()) {}
  /// The law p.law on parameters p for every pair.
  explicit SinteringLaws(const SinteringParams& p);
  /// Replaces the parameters of the material pair (a, b) (either order); p.law must be the table's law.
  void set_pair(int a, int b, const SinteringParams& p);
  /// Calls f(table) with the table as its own law's LawTable (once per loop, not per contact).
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), table_);
  }
  const SinteringParams& reference_params() const;
  const std::string& keyword() const { return reference_params().law; }
  /// True if any pair's law has a non-zero particle–plane η.
  bool any_plane_shear() const;

 private:
  SinteringLawTable table_;
};

}  // namespace sinter
