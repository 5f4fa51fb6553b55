// The MPI communicator behind a Comm, for the code that calls MPI itself (parallel HDF5, shared
// windows, MPI_Abort). Only such code includes <mpi.h>.
#pragma once

#include <mpi.h>

#include "sable/parallel/comm.hpp"

namespace sable {

struct CommHandle {
  MPI_Comm comm;
};

inline MPI_Comm mpi_comm(const Comm& c) { return c.handle().comm; }

}  // namespace sable
