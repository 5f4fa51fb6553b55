// A bulk material: what a grain or a wall is made of.
#pragma once

#include <string>

namespace sable {

struct Material {
  std::string name;
  double density = 0.0;  // kg/m³ (grains only; walls are rigid)
  double young = 0.0;    // Y, Pa
  double poisson = 0.0;  // ν, -

  double shear_modulus() const { return young / (2.0 * (1.0 + poisson)); }
};

}  // namespace sable
