#include "models/law_registry.hpp"

#include "core/error.hpp"

namespace sinter {

namespace {
template <class Law>
SinteringLawTable make_table(const SinteringParams& p) {
  return SinteringLawTable(std::in_place_type<LawTable<Law>>, Law(p));
}
}  // namespace

const std::vector<SinteringLawRow>& sintering_law_registry() {
  static const std::vector<SinteringLawRow> rows = {
      {"bouvard-mcmeeking", "grain-boundary diffusion with Coble bond growth (docs/physics.md E1-E4)", make_table<SinteringLaw>},
      {"frenkel", "viscous flow of a glass phase (Frenkel), neck-size independent resistance", make_table<FrenkelLaw>},
  };
  return rows;
}

std::vector<std::string> sintering_law_keywords() {
  std::vector<std::string> out;
  for (const auto& r : sintering_law_registry()) out.emplace_back(r.keyword);
  return out;
}

const SinteringLawRow& find_sintering_law(const std::string& keyword) {
  std::string known;
  for (const auto& r : sintering_law_registry()) {
    if (keyword == r.keyword) return r;
    known += std::string(known.empty() ? "" : ", ") + r.keyword;
  }
  SINTER_VERIFY(false, InputError, "unknown sintering law \"" << keyword << "\" (known: " << known << ")");
  throw InputError("unreachable");
}

SinteringLaws::SinteringLaws(const SinteringParams& p) : table_(find_sintering_law(p.law).make(p)) {}

void SinteringLaws::set_pair(int a, int b, const SinteringParams& p) {
  SINTER_VERIFY(p.law == keyword(), InputError,
                "sintering law of a material pair: \"" << p.law << "\" differs from the run's \"" << keyword()
                                                      << "\" (one law per run; its parameters per pair)");
  std::visit([&](auto& t) { t.set_pair(a, b, p); }, table_);
}

const SinteringParams& SinteringLaws::reference_params() const {
  return visit([](const auto& t) -> const SinteringParams& { return t.reference().params(); });
}

bool SinteringLaws::any_plane_shear() const {
  return visit([](const auto& t) { return t.any([](const auto& l) { return l.params().eta_plane > 0; }); });
}

}  // namespace sinter
