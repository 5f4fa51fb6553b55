// Owning wrappers for HDF5 identifiers: every handle is closed exactly once, also on exceptions.
#pragma once

#include <hdf5.h>

#include <string>
#include <utility>
#include <vector>

#include "sable/core/error.hpp"

namespace sable::h5 {

class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close, const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw RunError("HDF5: cannot " + what);
  }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
      close_ = o.close_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

Handle create_file(const std::string& path);
Handle open_file_readonly(const std::string& path);
Handle create_group(hid_t parent, const std::string& name);

// Datasets of rows × cols values (cols = 1 for a vector).
void write_doubles(hid_t group, const std::string& name, const std::vector<double>& data, std::size_t cols);
void write_int64(hid_t group, const std::string& name, const std::vector<long long>& data, std::size_t cols);
void write_attribute(hid_t obj, const std::string& name, double value);
void write_attribute(hid_t obj, const std::string& name, long long value);
void write_attribute(hid_t obj, const std::string& name, const std::string& value);

std::vector<double> read_doubles(hid_t group, const std::string& name);
double read_attribute_double(hid_t obj, const std::string& name);
long long read_attribute_int64(hid_t obj, const std::string& name);
std::string read_attribute_string(hid_t obj, const std::string& name);
bool has_attribute(hid_t obj, const std::string& name);
std::vector<long long> read_int64(hid_t group, const std::string& name);

}  // namespace sable::h5
