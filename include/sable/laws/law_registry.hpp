// The one place that lists the laws a scene may name. A scene's choice is resolved once, at load
// time, into three variants; std::visit over them then picks a force kernel compiled for exactly
// that combination (sim/pair_interaction.hpp). Adding a law: its own header, one line here, its test.
#pragma once

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "sable/core/error.hpp"
#include "sable/laws/cohesion_capillary.hpp"
#include "sable/laws/cohesion_constant.hpp"
#include "sable/laws/cohesion_linear.hpp"
#include "sable/laws/cohesion_none.hpp"
#include "sable/laws/law_parameter.hpp"
#include "sable/laws/normal_hertz.hpp"
#include "sable/laws/normal_linear.hpp"
#include "sable/laws/tangential_none.hpp"
#include "sable/laws/tangential_regularized.hpp"
#include "sable/laws/tangential_spring.hpp"

namespace sable {

// A law together with its per-material-pair parameters.
template <class Law>
struct Bound {
  using law = Law;
  PairTable<typename Law::Pair> table;
};

using NormalModel = std::variant<Bound<LinearSpring>, Bound<HertzSpring>>;
using TangentialModel = std::variant<Bound<NoFriction>, Bound<RegularizedCoulomb>, Bound<TangentialSpring>>;
using CohesionModel = std::variant<Bound<NoCohesion>, Bound<CapillaryBridge>, Bound<LinearCohesion>, Bound<ConstantCohesion>>;

namespace detail {

template <class Model, std::size_t... k>
std::vector<std::string> law_names(std::index_sequence<k...>) {
  return {std::string(std::variant_alternative_t<k, Model>::law::name)...};
}

// Sets `model` to alternative k if its law is called `name`.
template <class Model, std::size_t k>
bool make_if_named(Model& model, const std::string& name, const PairTable<PairProperties>& props) {
  using B = std::variant_alternative_t<k, Model>;
  if (name != B::law::name) return false;
  model = B{PairTable<typename B::law::Pair>::build(props, &B::law::Pair::from)};
  return true;
}

template <class Model, std::size_t... k>
bool make_named(Model& model, const std::string& name, const PairTable<PairProperties>& props,
                std::index_sequence<k...>) {
  return (make_if_named<Model, k>(model, name, props) || ...);
}

}  // namespace detail

template <class Model>
std::vector<std::string> law_names() {
  return detail::law_names<Model>(std::make_index_sequence<std::variant_size_v<Model>>{});
}

// The model of the law called `name`, its parameters built from the pair table; throws
// InputError naming the known laws when there is none of that name.
template <class Model>
Model make_law(const std::string& name, const PairTable<PairProperties>& props, const std::string& where) {
  Model model;
  if (!detail::make_named(model, name, props, std::make_index_sequence<std::variant_size_v<Model>>{})) {
    std::string known;
    for (const auto& n : law_names<Model>()) known += (known.empty() ? "" : ", ") + n;
    throw InputError(where + ": unknown law '" + name + "' (known: " + known + ")");
  }
  return model;
}

template <class Model>
std::string law_name(const Model& m) {
  return std::visit([](const auto& b) { return std::string(std::decay_t<decltype(b)>::law::name); }, m);
}

struct LawSet {
  NormalModel normal;
  TangentialModel tangential;
  CohesionModel cohesion;

  // Doubles of contact history each pair carries: tangential state, then cohesion state.
  int pair_history_width() const;
  int wall_history_width() const;
  // Largest gap at which any pair interacts (m): 0 for dry scenes.
  double cohesion_range() const;
  // Reverses the orientation of a pair's history (the pair seen from the other body).
  void flip_pair_state(double* state) const;
  void flip_wall_state(double* state) const;
};

// Every parameter of the registry's laws, each key once (laws that read one share its record), in
// registry order: what an interactions entry may hold beside `materials`.
const std::vector<LawParameter>& law_parameters();
// The parameters of the cohesion laws alone.
const std::vector<LawParameter>& cohesion_law_parameters();

LawSet make_law_set(const std::string& normal, const std::string& tangential, const std::string& cohesion,
                    const PairTable<PairProperties>& props, const std::string& where);

}  // namespace sable
