#include "sable/io/output_dir.hpp"

#include <filesystem>
#include <fstream>

#include "sable/core/error.hpp"

namespace sable {

namespace fs = std::filesystem;

std::string prepare_output_dir(const std::string& explicit_dir, const std::string& scene_name) {
  std::error_code ec;
  if (!explicit_dir.empty()) {
    const fs::path d(explicit_dir);
    if (fs::exists(d, ec)) {
      if (!fs::is_directory(d, ec)) throw InputError("--out " + explicit_dir + ": exists and is not a folder");
      if (!fs::is_empty(d, ec)) {
        // Say what is there: a folder of the user's own files is not an earlier run.
        const bool a_run = fs::exists(d / "series.csv", ec) || fs::exists(d / "snapshots", ec) || fs::exists(d / "scene.yaml", ec);
        throw InputError("--out " + explicit_dir + (a_run ? ": the folder holds an earlier run (series.csv, snapshots/ or scene.yaml)"
                                                          : ": the folder is not empty") +
                         "; sable writes only into a new or empty folder and never overwrites: choose another");
      }
    }
    fs::create_directories(d, ec);
    if (ec) throw InputError("--out " + explicit_dir + ": cannot create the folder: " + ec.message());
    const fs::path probe = d / ".sable-write-test";
    std::ofstream t(probe);
    if (!t) throw InputError("--out " + explicit_dir + ": the folder cannot be written");
    t.close();
    fs::remove(probe, ec);
    return d.string();
  }
  const fs::path base = fs::path("results") / scene_name;
  fs::path d = base;
  for (int k = 2; fs::exists(d, ec); ++k) d = base.string() + "-" + std::to_string(k);
  fs::create_directories(d, ec);
  if (ec) throw InputError(d.string() + ": cannot create the results folder: " + ec.message());
  return d.string();
}

std::string prepare_output_dir(const Comm& comm, const std::string& explicit_dir, const std::string& scene_name) {
  std::string dir, error;
  if (comm.root()) {
    try {
      dir = prepare_output_dir(explicit_dir, scene_name);
      fs::create_directories(dir + "/snapshots");
    } catch (const InputError& e) {
      error = e.what();
    }
  }
  comm.broadcast(dir, 0);
  comm.broadcast(error, 0);
  if (!error.empty()) throw InputError(error);
  return dir;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw RunError(tmp + ": write failed");
  }
  fs::rename(tmp, path);
}

}  // namespace sable
