// SPDX-License-Identifier: Apache-2.0
// The ranks of an MPI launch (mpirun -np K, srun): each takes every K-th run. Without MPI in the
// build, or when the program was not started by an MPI launcher, there is one rank.
#pragma once

namespace pdem {

class Cluster {
 public:
  // Initialises MPI only when a launcher's environment (OMPI_COMM_WORLD_SIZE, PMI_SIZE,
  // PMIX_RANK) shows one started us; finalises in the destructor.
  Cluster();
  ~Cluster();
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  int local_size() const { return local_size_; }  // ranks on this machine
  bool mpi() const { return mpi_; }
  static bool built_with_mpi();

  // Waits for every rank without spinning (a rank that finished early must not take the CPU from
  // the simulations of the others); returns the sum of `value` over the ranks.
  int wait_and_sum(int value);

 private:
  int rank_ = 0, size_ = 1, local_size_ = 1;
  bool mpi_ = false;
};

}  // namespace pdem
