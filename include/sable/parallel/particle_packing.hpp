// Particles as bytes, field by field in the order of ParticleStore::for_each_field, so that a
// field added to the store is carried by migration and ghost exchange with no change here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

#include "sable/core/error.hpp"
#include "sable/particles/particle_store.hpp"

namespace sable {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::byte>& buf) : buf_(buf) {}
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = buf_.size();
    buf_.resize(at + sizeof(T));
    std::memcpy(buf_.data() + at, &v, sizeof(T));
  }
  void put_bytes(const void* p, std::size_t n) {
    const std::size_t at = buf_.size();
    buf_.resize(at + n);
    if (n > 0) std::memcpy(buf_.data() + at, p, n);
  }

 private:
  std::vector<std::byte>& buf_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> buf) : buf_(buf) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    get_bytes(&v, sizeof(T));
    return v;
  }
  void get_bytes(void* p, std::size_t n) {
    if (pos_ + n > buf_.size()) throw RunError("message shorter than its contents (internal error)");
    if (n > 0) std::memcpy(p, buf_.data() + pos_, n);
    pos_ += n;
  }
  bool done() const { return pos_ == buf_.size(); }

 private:
  std::span<const std::byte> buf_;
  std::size_t pos_ = 0;
};

// Which fields a message carries.
struct Carry {
  enum class Kind : std::uint8_t {
    all,           // migration: the particle changes owner with its whole state
    ghost_build,   // a new ghost: every field a ghost keeps (on_rebuild and every_step)
    ghost_update,  // a ghost's every_step fields of `fields`
  };
  Kind kind = Kind::all;
  FieldSet fields;

  static const Carry all;
  static const Carry ghost_build;
  // The update of the fields `f` (the scene's laws' partner fields every step; all of them
  // before probes read the ghosts).
  static constexpr Carry ghost_update(FieldSet f) { return {Kind::ghost_update, f}; }
};
inline constexpr Carry Carry::all{Carry::Kind::all, {}};
inline constexpr Carry Carry::ghost_build{Carry::Kind::ghost_build, {}};

inline bool carried(const FieldInfo& f, Carry c) {
  switch (c.kind) {
    case Carry::Kind::all: return true;
    case Carry::Kind::ghost_build: return f.ghost != GhostCarry::never;
    case Carry::Kind::ghost_update: return f.ghost == GhostCarry::every_step && c.fields.contains(f.step);
  }
  return false;
}

// Bytes one particle takes in a message of the given kind.
inline std::size_t packed_bytes(const ParticleStore& p, Carry c) {
  std::size_t b = 0;
  p.for_each_field([&](const FieldInfo& f, const auto& field) {
    if (carried(f, c)) b += sizeof(typename std::decay_t<decltype(field)>::value_type);
  });
  return b;
}

inline void pack_particle(ParticleStore& p, std::size_t i, Carry c, ByteWriter& out) {
  p.for_each_field([&](const FieldInfo& f, auto& field) {
    if (carried(f, c)) out.put(field[i]);
  });
}

// Writes the carried fields of one particle into slot i (fields not carried are left as they are).
inline void unpack_particle(ParticleStore& p, std::size_t i, Carry c, ByteReader& in) {
  p.for_each_field([&](const FieldInfo& f, auto& field) {
    using T = typename std::decay_t<decltype(field)>::value_type;
    if (carried(f, c)) field[i] = in.get<T>();
  });
}

// The carried fields of the particles `which`, one field after another (a gather per field), into
// `out`, resized to fit: ghost builds and the every-step ghost update, where copying particle after
// particle spent more time walking the field list than copying (docs/performance.md, session 14).
inline void pack_fields(const ParticleStore& p, std::span<const std::uint32_t> which, Carry c, std::vector<std::byte>& out) {
  out.resize(which.size() * packed_bytes(p, c));
  std::byte* at = out.data();
  p.for_each_field([&](const FieldInfo& f, const auto& field) {
    using T = typename std::decay_t<decltype(field)>::value_type;
    if (!carried(f, c)) return;
    for (const auto i : which) {
      std::memcpy(at, &field[i], sizeof(T));
      at += sizeof(T);
    }
  });
}

// The segments of what pack_fields packed for `count` particles, one a carried field, as spans of
// `packed`: the message's layout, which a segmented exchange follows (Comm::start_exchange).
// `out` is cleared and keeps its storage, so that a step allocates nothing.
template <class Byte>
void packed_segments(const ParticleStore& p, Carry c, std::size_t count, Byte* packed, std::vector<std::span<Byte>>& out) {
  out.clear();
  p.for_each_field([&](const FieldInfo& f, const auto& field) {
    if (!carried(f, c)) return;
    const std::size_t bytes = count * sizeof(typename std::decay_t<decltype(field)>::value_type);
    out.emplace_back(packed, bytes);
    packed += bytes;
  });
}

// The same segments as the carried fields' own storage for the slots [first, first + count): a
// message in that layout can be received straight into them, with nothing to unpack.
inline void field_segments(ParticleStore& p, Carry c, std::size_t first, std::size_t count,
                           std::vector<std::span<std::byte>>& out) {
  out.clear();
  p.for_each_field([&](const FieldInfo& f, auto& field) {
    if (carried(f, c)) out.push_back(std::as_writable_bytes(std::span(field.data() + first, count)));
  });
}

// Writes what pack_fields packed into the slots `slots` (fields not carried are left as they are).
inline void unpack_fields(ParticleStore& p, std::span<const std::uint32_t> slots, Carry c, std::span<const std::byte> in) {
  if (in.size() != slots.size() * packed_bytes(p, c)) throw RunError("ghost update of unexpected size (internal error)");
  const std::byte* at = in.data();
  p.for_each_field([&](const FieldInfo& f, auto& field) {
    using T = typename std::decay_t<decltype(field)>::value_type;
    if (!carried(f, c)) return;
    for (const auto s : slots) {
      std::memcpy(&field[s], at, sizeof(T));
      at += sizeof(T);
    }
  });
}

}  // namespace sable
