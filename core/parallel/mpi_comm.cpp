#include "core/parallel/mpi_comm.hpp"

#include <mpi.h>

#include <cstdlib>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"

namespace dem {

namespace {
/// Throws unless an MPI call succeeded (the default handler aborts first; kept for clarity).
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw Error(fmt::format("MPI: {} failed (error {})", what, rc));
}
int asCount(std::size_t n, const char* what) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Error(fmt::format("MPI: {} of {} bytes is more than one message takes (2^31 - 1)", what, n));
  return static_cast<int>(n);
}
}  // namespace

bool launchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

MpiComm::MpiComm(int* argc, char*** argv) {
  int ready = 0;
  MPI_Initialized(&ready);
  if (!ready) {
    int provided = 0;
    check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiComm::~MpiComm() {
  int done = 0;
  MPI_Finalized(&done);
  if (!done) MPI_Finalize();
}

void MpiComm::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

void MpiComm::minMax(float lo[3], float hi[3]) const {
  check(MPI_Allreduce(MPI_IN_PLACE, lo, 3, MPI_FLOAT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce(min)");
  check(MPI_Allreduce(MPI_IN_PLACE, hi, 3, MPI_FLOAT, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce(max)");
}

void MpiComm::max(double* v, std::size_t n) const {
  check(MPI_Allreduce(MPI_IN_PLACE, v, asCount(n, "a reduction"), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD),
        "MPI_Allreduce(max)");
}

void MpiComm::anyOf(std::uint8_t* v, std::size_t n) const {
  check(MPI_Allreduce(MPI_IN_PLACE, v, asCount(n, "a reduction"), MPI_UNSIGNED_CHAR, MPI_BOR, MPI_COMM_WORLD),
        "MPI_Allreduce(or)");
}

void MpiComm::sum(std::uint64_t* v, std::size_t n) const {
  check(MPI_Allreduce(MPI_IN_PLACE, v, asCount(n, "a reduction"), MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD),
        "MPI_Allreduce(sum)");
}

void MpiComm::exchange(const std::vector<Bytes>& out, std::vector<Bytes>& in, bool sizesKnown) const {
  const auto n = static_cast<std::size_t>(size_);
  in.resize(n);
  if (!sizesKnown) {
    std::vector<std::uint64_t> sendCounts(n), recvCounts(n);
    for (std::size_t r = 0; r < n; ++r) sendCounts[r] = out[r].size();
    check(MPI_Alltoall(sendCounts.data(), 1, MPI_UINT64_T, recvCounts.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD),
          "MPI_Alltoall");
    for (std::size_t r = 0; r < n; ++r) in[r].resize(recvCounts[r]);
  }
  // Point to point, only the non-empty messages (a split along one axis has two neighbours).
  // Kept between calls: the ghost refresh exchanges every step and allocates nothing.
  std::vector<MPI_Request>& requests = requests_;
  requests.clear();
  for (std::size_t r = 0; r < n; ++r)
    if (!in[r].empty() && static_cast<int>(r) != rank_) {
      requests.emplace_back();
      check(MPI_Irecv(in[r].data(), asCount(in[r].size(), "a message"), MPI_BYTE, static_cast<int>(r), 7,
                      MPI_COMM_WORLD, &requests.back()),
            "MPI_Irecv");
    }
  for (std::size_t r = 0; r < n; ++r)
    if (!out[r].empty() && static_cast<int>(r) != rank_) {
      requests.emplace_back();
      check(MPI_Isend(out[r].data(), asCount(out[r].size(), "a message"), MPI_BYTE, static_cast<int>(r), 7,
                      MPI_COMM_WORLD, &requests.back()),
            "MPI_Isend");
    }
  if (!out[static_cast<std::size_t>(rank_)].empty())
    in[static_cast<std::size_t>(rank_)] = out[static_cast<std::size_t>(rank_)];
  check(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
}

Bytes MpiComm::gather(const Bytes& mine) const {
  const int count = asCount(mine.size(), "a gather");
  std::vector<int> counts(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_));
  check(MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
  Bytes all;
  if (rank_ == 0) {
    std::size_t total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[static_cast<std::size_t>(r)] = asCount(total, "a gather");
      total += static_cast<std::size_t>(counts[static_cast<std::size_t>(r)]);
    }
    asCount(total, "a gather");
    all.resize(total);
  }
  check(
      MPI_Gatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE, 0, MPI_COMM_WORLD),
      "MPI_Gatherv");
  return all;
}

void MpiComm::broadcast(Bytes& data) const {
  std::uint64_t n = data.size();
  check(MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "MPI_Bcast");
  data.resize(n);
  check(MPI_Bcast(data.data(), asCount(n, "a broadcast"), MPI_BYTE, 0, MPI_COMM_WORLD), "MPI_Bcast");
}

}  // namespace dem
