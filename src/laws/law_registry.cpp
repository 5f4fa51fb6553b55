#include "sable/laws/law_registry.hpp"

#include <algorithm>

namespace sable {

int LawSet::pair_history_width() const {
  return std::visit([](const auto& t, const auto& c) {
    return std::decay_t<decltype(t)>::law::state_size + std::decay_t<decltype(c)>::law::state_size;
  }, tangential, cohesion);
}

int LawSet::wall_history_width() const {
  return std::visit([](const auto& t) { return std::decay_t<decltype(t)>::law::state_size; }, tangential);
}

double LawSet::cohesion_range() const {
  return std::visit([](const auto& c) {
    using L = typename std::decay_t<decltype(c)>::law;
    double r = 0.0;
    for (const auto& p : c.table.values()) r = std::max(r, L::range(p));
    return r;
  }, cohesion);
}

void LawSet::flip_pair_state(double* state) const {
  std::visit([state](const auto& t, const auto& c) {
    using T = typename std::decay_t<decltype(t)>::law;
    using C = typename std::decay_t<decltype(c)>::law;
    T::flip(state);
    C::flip(state + T::state_size);
  }, tangential, cohesion);
}

void LawSet::flip_wall_state(double* state) const {
  std::visit([state](const auto& t) { std::decay_t<decltype(t)>::law::flip(state); }, tangential);
}

LawSet make_law_set(const std::string& normal, const std::string& tangential, const std::string& cohesion,
                    const PairTable<PairProperties>& props, const std::string& where) {
  return {make_law<NormalModel>(normal, props, where + ".normal"),
          make_law<TangentialModel>(tangential, props, where + ".tangential"),
          make_law<CohesionModel>(cohesion, props, where + ".cohesion")};
}

}  // namespace sable
