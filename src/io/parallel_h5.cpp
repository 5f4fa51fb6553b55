#include "sable/io/parallel_h5.hpp"
#include "sable/parallel/mpi_comm.hpp"

namespace sable::h5 {

Handle create_parallel_file(const std::string& path, const Comm& comm) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "create file access list");
  H5Pset_fapl_mpio(fapl.get(), mpi_comm(comm), MPI_INFO_NULL);
  return Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, "create " + path);
}

Handle open_parallel_file(const std::string& path, const Comm& comm) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // failures become exceptions, not stack dumps
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "create file access list");
  H5Pset_fapl_mpio(fapl.get(), mpi_comm(comm), MPI_INFO_NULL);
  return Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "open " + path);
}

Handle open_group(hid_t parent, const std::string& name) {
  return Handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose, "open group " + name);
}

bool has_link(hid_t parent, const std::string& name) { return H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0; }

namespace {

// A dataset of (sum of rows over ranks) × cols, created collectively; this rank's first row in it.
struct RowsDataset {
  Handle set;
  hsize_t offset = 0, total = 0;
  int dims = 1;
};

template <class T>
RowsDataset create_rows(hid_t group, const std::string& name, std::size_t rows, std::size_t cols, const Comm& comm) {
  long long mine = static_cast<long long>(rows), offset = 0, total = 0;
  MPI_Exscan(&mine, &offset, 1, MPI_LONG_LONG, MPI_SUM, mpi_comm(comm));
  if (comm.rank() == 0) offset = 0;
  MPI_Allreduce(&mine, &total, 1, MPI_LONG_LONG, MPI_SUM, mpi_comm(comm));
  RowsDataset d;
  d.dims = cols > 1 ? 2 : 1;
  hsize_t dims[2] = {static_cast<hsize_t>(total), cols};
  Handle space(H5Screate_simple(d.dims, dims, nullptr), H5Sclose, "create dataspace " + name);
  d.set = Handle(H5Dcreate2(group, name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 H5Dclose, "create dataset " + name);
  d.offset = static_cast<hsize_t>(offset);
  d.total = static_cast<hsize_t>(total);
  return d;
}

}  // namespace

template <class T>
RowAppender<T>::RowAppender(hid_t group, const std::string& name, std::size_t rows, std::size_t cols, const Comm& comm)
    : name_(name), cols_(cols) {
  RowsDataset d = create_rows<T>(group, name, rows, cols, comm);
  set_ = std::move(d.set);
  next_ = d.offset;
  end_ = d.offset + rows;
  dims_ = d.dims;
}

template <class T>
void RowAppender<T>::append(const T* data, std::size_t rows) {
  if (rows == 0) return;
  if (next_ + rows > end_) throw RunError("HDF5: more rows appended to " + name_ + " than announced (internal error)");
  hsize_t start[2] = {next_, 0}, count[2] = {rows, cols_};
  Handle file_sel(H5Dget_space(set_.get()), H5Sclose, "select in " + name_);
  H5Sselect_hyperslab(file_sel.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle mem(H5Screate_simple(dims_, count, nullptr), H5Sclose, "create memory space " + name_);
  if (H5Dwrite(set_.get(), native_type<T>(), mem.get(), file_sel.get(), H5P_DEFAULT, data) < 0)
    throw RunError("HDF5: cannot write dataset " + name_);
  next_ += rows;
}

template <class T>
void write_rows(hid_t group, const std::string& name, const T* data, std::size_t rows, std::size_t cols, const Comm& comm) {
  const RowsDataset d = create_rows<T>(group, name, rows, cols, comm);
  const Handle& set = d.set;
  const int rank = d.dims;
  if (d.total == 0) return;  // nothing to write (a collective write into an empty dataset fails)
  hsize_t start[2] = {d.offset, 0}, count[2] = {rows, cols};
  Handle file_sel(H5Dget_space(set.get()), H5Sclose, "select in " + name);
  Handle mem(H5Screate_simple(rank, count, nullptr), H5Sclose, "create memory space " + name);
  if (rows == 0) {
    H5Sselect_none(file_sel.get());
    H5Sselect_none(mem.get());
  } else {
    H5Sselect_hyperslab(file_sel.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  }
  Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose, "create transfer list");
  if (comm.size() > 1) H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE);
  // A rank with no rows still takes part in the collective write, with a valid (unused) buffer.
  const T none{};
  if (H5Dwrite(set.get(), native_type<T>(), mem.get(), file_sel.get(), dxpl.get(), rows == 0 ? &none : data) < 0)
    throw RunError("HDF5: cannot write dataset " + name);
}

std::pair<std::size_t, std::size_t> shape(hid_t group, const std::string& name) {
  Handle set(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name);
  Handle space(H5Dget_space(set.get()), H5Sclose, "read dataspace " + name);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1 || rank > 2) throw RunError("HDF5: dataset " + name + " is not a table");
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  return {static_cast<std::size_t>(dims[0]), rank == 2 ? static_cast<std::size_t>(dims[1]) : 1u};
}

template <class T>
std::vector<T> read_rows(hid_t group, const std::string& name, std::size_t first, std::size_t count) {
  const auto [rows, cols] = shape(group, name);
  if (first + count > rows) throw RunError("HDF5: dataset " + name + " has fewer rows than expected");
  Handle set(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name);
  Handle file_sel(H5Dget_space(set.get()), H5Sclose, "select in " + name);
  const int rank = H5Sget_simple_extent_ndims(file_sel.get());
  hsize_t start[2] = {first, 0}, n[2] = {count, cols};
  std::vector<T> out(count * cols);
  if (count == 0) return out;
  H5Sselect_hyperslab(file_sel.get(), H5S_SELECT_SET, start, nullptr, n, nullptr);
  Handle mem(H5Screate_simple(rank, n, nullptr), H5Sclose, "create memory space " + name);
  if (H5Dread(set.get(), native_type<T>(), mem.get(), file_sel.get(), H5P_DEFAULT, out.data()) < 0)
    throw RunError("HDF5: cannot read dataset " + name);
  return out;
}

template void write_rows<double>(hid_t, const std::string&, const double*, std::size_t, std::size_t, const Comm&);
template void write_rows<std::int64_t>(hid_t, const std::string&, const std::int64_t*, std::size_t, std::size_t, const Comm&);
template void write_rows<std::int32_t>(hid_t, const std::string&, const std::int32_t*, std::size_t, std::size_t, const Comm&);
template void write_rows<char>(hid_t, const std::string&, const char*, std::size_t, std::size_t, const Comm&);
template class RowAppender<double>;
template class RowAppender<std::int64_t>;
template std::vector<char> read_rows<char>(hid_t, const std::string&, std::size_t, std::size_t);
template std::vector<double> read_rows<double>(hid_t, const std::string&, std::size_t, std::size_t);
template std::vector<std::int64_t> read_rows<std::int64_t>(hid_t, const std::string&, std::size_t, std::size_t);
template std::vector<std::int32_t> read_rows<std::int32_t>(hid_t, const std::string&, std::size_t, std::size_t);

}  // namespace sable::h5
