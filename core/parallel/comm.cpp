#include "core/parallel/comm.hpp"

namespace dem {

std::vector<std::int32_t> splitPlanes(const std::vector<std::uint64_t>& counts, int ranks) {
  const auto planes = static_cast<std::int32_t>(counts.size());
  std::uint64_t total = 0;
  for (std::uint64_t c : counts) total += c;
  std::vector<std::int32_t> bounds(static_cast<std::size_t>(ranks) + 1, planes);
  bounds[0] = 0;
  // Rank r's range ends at the first plane where the running count reaches (r + 1) / ranks of
  // the total (integer arithmetic: the same split everywhere), with at least one plane for each
  // rank while there are planes left, and the plane that crosses it kept where that is nearer.
  __extension__ typedef unsigned __int128 U128;  // GCC and Clang
  std::uint64_t running = 0;
  std::int32_t next = 0;
  for (int r = 0; r < ranks - 1; ++r) {
    const auto goal = static_cast<std::uint64_t>(static_cast<U128>(total) * static_cast<unsigned>(r + 1) /
                                                 static_cast<unsigned>(ranks));
    const std::int32_t first = next;
    if (next < planes) running += counts[static_cast<std::size_t>(next++)];
    while (next < planes && running < goal) running += counts[static_cast<std::size_t>(next++)];
    // The plane that crossed the goal stays only if that leaves the total nearer it.
    if (next - first > 1 && running > goal) {
      const std::uint64_t last = counts[static_cast<std::size_t>(next - 1)];
      if (running - goal > goal - (running - last)) {
        running -= last;
        --next;
      }
    }
    bounds[static_cast<std::size_t>(r) + 1] = next;
  }
  return bounds;
}

}  // namespace dem
