#pragma once
/// The processes a world is split over (domain decomposition), as the few collective
/// operations the world needs. core/ sees only this interface; the MPI communicator behind it
/// lives in core/parallel/mpi_comm.cpp, built where OpenMPI is found (DEM_MPI).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dem {

/// Bytes sent to or received from one process.
using Bytes = std::vector<std::byte>;

class Comm {
 public:
  virtual ~Comm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// In place on every process: lo the smallest of every process's lo, hi the largest hi.
  virtual void minMax(float lo[3], float hi[3]) const = 0;
  /// In place on every process: the largest of every process's v[k] (exact in any order).
  virtual void max(double* v, std::size_t n) const = 0;
  /// In place on every process: the bitwise or of every process's v[k].
  virtual void anyOf(std::uint8_t* v, std::size_t n) const = 0;
  /// In place on every process: the sum of every process's v[k] (integers: exact).
  virtual void sum(std::uint64_t* v, std::size_t n) const = 0;
  /// Sends out[r] to process r and fills in[r] with what r sent here (every process at once);
  /// out and in have size() entries. With `sizesKnown`, in[r] already has the size r sends
  /// (the ghost updates between builds: no counts are exchanged, only non-empty messages).
  virtual void exchange(const std::vector<Bytes>& out, std::vector<Bytes>& in, bool sizesKnown) const = 0;
  /// Every process's bytes, concatenated in rank order, at process 0 (empty elsewhere).
  virtual Bytes gather(const Bytes& mine) const = 0;
  /// Process 0's bytes on every process.
  virtual void broadcast(Bytes& data) const = 0;
};

/// Appends the object representation of v to b (trivially copyable values).
template <class T>
void putBytes(Bytes& b, const T& v) {
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
/// Reads a T at offset `at` of b and moves `at` past it.
template <class T>
T takeBytes(const Bytes& b, std::size_t& at) {
  T v;
  std::copy(b.data() + at, b.data() + at + sizeof(T), reinterpret_cast<std::byte*>(&v));
  at += sizeof(T);
  return v;
}

/// The planes of cells along the split axis that each of `ranks` processes owns, as ranks + 1
/// boundaries: rank r owns [bounds[r], bounds[r + 1]). Contiguous ranges with about equal
/// grain counts (counts[k]: grains in plane k, summed over every process), so every process
/// computes the same split from the same counts. A range may be empty when there are fewer
/// planes than processes.
std::vector<std::int32_t> splitPlanes(const std::vector<std::uint64_t>& counts, int ranks);

}  // namespace dem
