#include "sable/laws/law_registry.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sable {

namespace {

template <class Law>
void add_parameters(std::vector<LawParameter>& out) {
  if constexpr (requires { Law::parameters; }) {
    for (const LawParameter& p : Law::parameters) {
      const auto same = std::find_if(out.begin(), out.end(), [&](const LawParameter& q) { return q.key == p.key; });
      if (same == out.end()) out.push_back(p);
      else if (same->number != p.number || same->flag != p.flag)
        throw std::logic_error("two laws name different fields '" + std::string(p.key) + "'");
    }
  }
}

template <class Model, std::size_t... k>
void add_model_parameters(std::vector<LawParameter>& out, std::index_sequence<k...>) {
  (add_parameters<typename std::variant_alternative_t<k, Model>::law>(out), ...);
}

template <class Model>
void add_model_parameters(std::vector<LawParameter>& out) {
  add_model_parameters<Model>(out, std::make_index_sequence<std::variant_size_v<Model>>{});
}

}  // namespace

const std::vector<LawParameter>& law_parameters() {
  static const std::vector<LawParameter> all = [] {
    std::vector<LawParameter> out;
    add_model_parameters<NormalModel>(out);
    add_model_parameters<TangentialModel>(out);
    add_model_parameters<CohesionModel>(out);
    return out;
  }();
  return all;
}

const std::vector<LawParameter>& cohesion_law_parameters() {
  static const std::vector<LawParameter> cohesion = [] {
    std::vector<LawParameter> out;
    add_model_parameters<CohesionModel>(out);
    return out;
  }();
  return cohesion;
}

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
