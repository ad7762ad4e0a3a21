#pragma once
/// Comm over MPI_COMM_WORLD (OpenMPI), for `mpirun -np R dem ...`.
#include <mpi.h>

#include <vector>

#include "core/parallel/comm.hpp"

namespace dem {

/// Whether this process was started by mpirun or mpiexec (their environment is set): a plain
/// `dem` never initialises MPI, so it starts as fast as a build without it.
bool launchedByMpi();

class MpiComm final : public Comm {
 public:
  /// Initialises MPI (funneled: only the main thread calls it; OpenMP threads run between).
  MpiComm(int* argc, char*** argv);
  /// Finalises MPI.
  ~MpiComm() override;
  MpiComm(const MpiComm&) = delete;
  MpiComm& operator=(const MpiComm&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void minMax(float lo[3], float hi[3]) const override;
  void max(double* v, std::size_t n) const override;
  void anyOf(std::uint8_t* v, std::size_t n) const override;
  void sum(std::uint64_t* v, std::size_t n) const override;
  void exchange(const std::vector<Bytes>& out, std::vector<Bytes>& in, bool sizesKnown) const override;
  Bytes gather(const Bytes& mine) const override;
  void broadcast(Bytes& data) const override;
  /// Ends every process (a fatal error on one: the others would wait for it forever).
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0, size_ = 1;
  mutable std::vector<MPI_Request> requests_;  // exchange()'s, reused
};

}  // namespace dem
