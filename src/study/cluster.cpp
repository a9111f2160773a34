// SPDX-License-Identifier: Apache-2.0
#include "study/cluster.hpp"

#include <chrono>
#include <cstdlib>
#include <thread>

#ifdef PDEM_WITH_MPI
// The C API only: OpenMPI's and MPICH's mpi.h pull in the deprecated C++ bindings otherwise.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace pdem {

bool Cluster::built_with_mpi() {
#ifdef PDEM_WITH_MPI
  return true;
#else
  return false;
#endif
}

#ifdef PDEM_WITH_MPI

Cluster::Cluster() {
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") ||
                        std::getenv("PMIX_RANK") || std::getenv("PMI_RANK");
  if (!launched) return;
  int inited = 0;
  MPI_Initialized(&inited);
  if (!inited) MPI_Init(nullptr, nullptr);
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
  MPI_Comm_size(local, &local_size_);
  MPI_Comm_free(&local);
}

Cluster::~Cluster() {
  if (mpi_) MPI_Finalize();
}

int Cluster::wait_and_sum(int value) {
  if (!mpi_) return value;
  int sum = 0;
  MPI_Request req;
  MPI_Iallreduce(&value, &sum, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD, &req);
  for (int done = 0;;) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return sum;
}

#else

Cluster::Cluster() = default;
Cluster::~Cluster() = default;
int Cluster::wait_and_sum(int value) {
  return value;
}

#endif

}  // namespace pdem
