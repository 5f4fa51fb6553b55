#include "sable/io/hdf5_handle.hpp"

namespace sable::h5 {

Handle create_file(const std::string& path) {
  return Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, "create " + path);
}

Handle open_file_readonly(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // failures become exceptions, not stack dumps on stderr
  return Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open " + path);
}

Handle create_group(hid_t parent, const std::string& name) {
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                "create group " + name);
}

namespace {
template <class T>
void write_dataset(hid_t group, const std::string& name, const std::vector<T>& data, std::size_t cols, hid_t type) {
  const hsize_t rows = cols ? data.size() / cols : 0;
  hsize_t dims[2] = {rows, cols};
  Handle space(H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr), H5Sclose, "create dataspace " + name);
  Handle set(H5Dcreate2(group, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
             "create dataset " + name);
  if (!data.empty() && H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw RunError("HDF5: cannot write dataset " + name);
}

template <class T>
std::vector<T> read_dataset(hid_t group, const std::string& name, hid_t type) {
  Handle set(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name);
  Handle space(H5Dget_space(set.get()), H5Sclose, "read dataspace " + name);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<T> out(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw RunError("HDF5: cannot read dataset " + name);
  return out;
}

void attribute(hid_t obj, const std::string& name, hid_t type, const void* value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "create attribute space");
  Handle attr(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
              "create attribute " + name);
  if (H5Awrite(attr.get(), type, value) < 0) throw RunError("HDF5: cannot write attribute " + name);
}
}  // namespace

void write_doubles(hid_t group, const std::string& name, const std::vector<double>& data, std::size_t cols) {
  write_dataset(group, name, data, cols, H5T_NATIVE_DOUBLE);
}
void write_int64(hid_t group, const std::string& name, const std::vector<long long>& data, std::size_t cols) {
  write_dataset(group, name, data, cols, H5T_NATIVE_LLONG);
}
std::vector<double> read_doubles(hid_t group, const std::string& name) {
  return read_dataset<double>(group, name, H5T_NATIVE_DOUBLE);
}
std::vector<long long> read_int64(hid_t group, const std::string& name) {
  return read_dataset<long long>(group, name, H5T_NATIVE_LLONG);
}
void write_attribute(hid_t obj, const std::string& name, double value) {
  attribute(obj, name, H5T_NATIVE_DOUBLE, &value);
}
void write_attribute(hid_t obj, const std::string& name, long long value) {
  attribute(obj, name, H5T_NATIVE_LLONG, &value);
}
void write_attribute(hid_t obj, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type");
  H5Tset_size(type.get(), value.size() + 1);
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  attribute(obj, name, type.get(), value.c_str());
}

namespace {
Handle open_attribute(hid_t obj, const std::string& name) {
  return Handle(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
}
}  // namespace

bool has_attribute(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

double read_attribute_double(hid_t obj, const std::string& name) {
  Handle a = open_attribute(obj, name);
  double v = 0.0;
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0) throw RunError("HDF5: cannot read attribute " + name);
  return v;
}

long long read_attribute_int64(hid_t obj, const std::string& name) {
  Handle a = open_attribute(obj, name);
  long long v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_LLONG, &v) < 0) throw RunError("HDF5: cannot read attribute " + name);
  return v;
}

std::string read_attribute_string(hid_t obj, const std::string& name) {
  Handle a = open_attribute(obj, name);
  Handle type(H5Aget_type(a.get()), H5Tclose, "read the type of attribute " + name);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    throw RunError("HDF5: attribute " + name + " is not a fixed-length string");
  const std::size_t n = H5Tget_size(type.get());
  std::string v(n, '\0');
  if (H5Aread(a.get(), type.get(), v.data()) < 0) throw RunError("HDF5: cannot read attribute " + name);
  v.resize(v.find('\0') == std::string::npos ? n : v.find('\0'));
  return v;
}

}  // namespace sable::h5
