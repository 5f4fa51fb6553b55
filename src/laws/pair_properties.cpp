#include "sable/laws/pair_properties.hpp"

namespace sable {

PairProperties material_pair(const Material& a, const Material& b) {
  PairProperties p;
  // physics.md "Normal contact" (Hertz E*) and "Friction" (Mindlin G*).
  p.effective_young = 1.0 / ((1.0 - a.poisson * a.poisson) / a.young + (1.0 - b.poisson * b.poisson) / b.young);
  p.effective_shear = 1.0 / ((2.0 - a.poisson) / a.shear_modulus() + (2.0 - b.poisson) / b.shear_modulus());
  return p;
}

}  // namespace sable
