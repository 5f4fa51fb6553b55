// The memory this process may still take on its node, so that a scene too large for the machine
// is refused before its grains are allocated (docs/reliability.md).
#pragma once

#include <cstdint>
#include <optional>

namespace sable {

// Bytes: SABLE_MEMORY_MIB if set (the memory sable's ranks on this node may use in all), else the
// least of /proc/meminfo's MemAvailable and the room left under the cgroup's memory.max (a batch
// job's limit); none if neither can be read. InputError if SABLE_MEMORY_MIB is no whole number
// of MiB.
std::optional<std::uint64_t> available_memory();

}  // namespace sable
