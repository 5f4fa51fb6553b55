// Collective HDF5 files shared by the ranks of a run (MPI-IO driver): every rank opens the file,
// each writes its own rows of a dataset as one hyperslab, all in one collective call. Rows are
// stacked in rank order. On one rank it is a plain HDF5 file.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "sable/io/hdf5_handle.hpp"
#include "sable/parallel/comm.hpp"

namespace sable::h5 {

// HDF5 memory type of a scalar element type.
template <class T>
hid_t native_type();
template <> inline hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> inline hid_t native_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> inline hid_t native_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <> inline hid_t native_type<char>() { return H5T_NATIVE_CHAR; }

Handle create_parallel_file(const std::string& path, const Comm& comm);
Handle open_parallel_file(const std::string& path, const Comm& comm);
Handle open_group(hid_t parent, const std::string& name);
bool has_link(hid_t parent, const std::string& name);

// Writes this rank's `rows` rows of `cols` values (row-major) into dataset `name`, whose global
// shape is (sum of rows over ranks) × cols (1-D when cols is 1). Collective.
template <class T>
void write_rows(hid_t group, const std::string& name, const T* data, std::size_t rows, std::size_t cols, const Comm& comm);

// A dataset filled in pieces: created collectively with this rank's row count, then each rank
// appends its rows in as many pieces as it likes (independent transfers, not collective), so that a
// large table is never held whole in memory. Rows are stacked in rank order, as write_rows does.
template <class T>
class RowAppender {
 public:
  RowAppender(hid_t group, const std::string& name, std::size_t rows, std::size_t cols, const Comm& comm);
  // The next `rows` rows of this rank (rows × cols values); at most the rows announced in all.
  void append(const T* data, std::size_t rows);

 private:
  std::string name_;
  Handle set_;
  std::size_t cols_ = 1;
  hsize_t next_ = 0, end_ = 0;  // this rank's next row and the end of its rows, in the dataset
  int dims_ = 1;
};

// Rows [first, first + count) of dataset `name` (count × cols values). Not collective.
template <class T>
std::vector<T> read_rows(hid_t group, const std::string& name, std::size_t first, std::size_t count);
// The number of rows and columns of a dataset.
std::pair<std::size_t, std::size_t> shape(hid_t group, const std::string& name);

}  // namespace sable::h5
