// The folder a run writes to. An earlier run's results are never overwritten: an explicit folder
// must be new or empty, the default one gets a fresh numbered name.
#pragma once

#include <string>

#include "sable/parallel/comm.hpp"

namespace sable {

// Creates and returns the run folder. explicit_dir: the user's --out (must not hold files);
// otherwise `results/<name>`, `results/<name>-2`, ... whichever is free. Throws InputError.
std::string prepare_output_dir(const std::string& explicit_dir, const std::string& scene_name);
// The same, decided on rank 0 (with its snapshots/ folder) and the same on every rank; an
// InputError is thrown on every rank alike.
std::string prepare_output_dir(const Comm& comm, const std::string& explicit_dir, const std::string& scene_name);

// Writes `text` to `path` through a temporary file and a rename, so a crash leaves no half file.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace sable
