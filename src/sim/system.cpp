#include "sable/sim/system.hpp"

namespace sable {

void System::rebind_laws(const std::string& where) {
  laws = make_law_set(law_names.normal, law_names.tangential, law_names.cohesion, pair_properties, where);
}

int System::material_index(const std::string& name) const {
  for (std::size_t k = 0; k < materials.size(); ++k)
    if (materials[k].name == name) return static_cast<int>(k);
  return -1;
}

}  // namespace sable
