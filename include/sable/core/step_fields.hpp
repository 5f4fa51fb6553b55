// The per-grain fields that change every step, named so that a contact law can say which of them
// it reads of the other body of a contact and the ghost exchange can carry exactly those
// (parallel/particle_packing.hpp). In core: particles and laws both name them.
#pragma once

#include <cstdint>
#include <initializer_list>

namespace sable {

// The per-grain fields that change every step on their owner. A contact law names those it reads
// of the other body (Law::partner_fields); every step's ghost update carries the fields that the
// scene's laws name, and no others (sim/pair_interaction.hpp, Interaction::partner_fields).
enum class StepField : std::uint8_t { position, velocity, angular_velocity, contact_count, water };

// A set of StepFields.
class FieldSet {
 public:
  constexpr FieldSet() = default;
  constexpr FieldSet(std::initializer_list<StepField> fields) {
    for (const StepField f : fields) bits_ |= bit(f);
  }
  static constexpr FieldSet all() {
    return {StepField::position, StepField::velocity, StepField::angular_velocity, StepField::contact_count,
            StepField::water};
  }
  constexpr bool contains(StepField f) const { return (bits_ & bit(f)) != 0; }
  constexpr bool contains(FieldSet s) const { return (bits_ & s.bits_) == s.bits_; }
  constexpr FieldSet operator|(FieldSet o) const { return FieldSet(bits_ | o.bits_); }
  constexpr bool operator==(const FieldSet&) const = default;

 private:
  constexpr explicit FieldSet(std::uint32_t bits) : bits_(bits) {}
  static constexpr std::uint32_t bit(StepField f) { return 1u << static_cast<unsigned>(f); }
  std::uint32_t bits_ = 0;
};

}  // namespace sable
