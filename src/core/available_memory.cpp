#include "sable/core/available_memory.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "sable/core/error.hpp"

namespace sable {

namespace {

std::optional<std::uint64_t> read_number(const char* path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return std::nullopt;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(word.c_str(), &end, 10);
  if (end == word.c_str() || *end != '\0') return std::nullopt;
  return v;
}

std::optional<std::uint64_t> mem_available() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream s(line.substr(13));
    unsigned long long kib = 0;
    if (s >> kib) return kib * 1024ULL;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::uint64_t> available_memory() {
  if (const char* v = std::getenv("SABLE_MEMORY_MIB"); v != nullptr && *v != '\0') {
    char* end = nullptr;
    const unsigned long long mib = std::strtoull(v, &end, 10);
    if (*end != '\0' || mib == 0 || mib > (1ULL << 40))
      throw InputError(std::string("SABLE_MEMORY_MIB=") + std::string(v).substr(0, 80) +
                       ": expected a whole number of MiB in [1, 1099511627776]");
    return static_cast<std::uint64_t>(mib) << 20;
  }
  std::optional<std::uint64_t> room = mem_available();
  const auto limit = read_number("/sys/fs/cgroup/memory.max");
  const auto used = read_number("/sys/fs/cgroup/memory.current");
  if (limit && used) {
    const std::uint64_t left = *limit > *used ? *limit - *used : 0;
    room = room ? std::min(*room, left) : left;
  }
  return room;
}

}  // namespace sable
