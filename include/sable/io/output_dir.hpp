// The folder a run writes to. An earlier run's results are never overwritten: an explicit folder
// must be new or empty, the default one gets a fresh numbered name.
#pragma once

#include <string>

namespace sable {

// Creates and returns the run folder. explicit_dir: the user's --out (must not hold files);
// otherwise `results/<name>`, `results/<name>-2`, ... whichever is free. Throws InputError.
std::string prepare_output_dir(const std::string& explicit_dir, const std::string& scene_name);

// Writes `text` to `path` through a temporary file and a rename, so a crash leaves no half file.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace sable
