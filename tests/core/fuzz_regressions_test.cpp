// Damaged checkpoints and scenes that the fuzz targets (tests/fuzz) turned up: each is refused
// with dem::Error, never a crash, another exception or an allocation of gigabytes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "core/integrate/stepper.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

namespace {

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// The seed checkpoint: a tiny scene written by `dem run` (tests/fuzz/corpus/checkpoint).
const std::string kSeed = std::string(DEM_SOURCE_DIR) + "/tests/fuzz/corpus/checkpoint/tiny_box.bin";

// readCheckpoint on `bytes`: true when it restored a world, false when it threw dem::Error;
// any other exception fails the test.
bool restores(const std::string& dir, const std::string& bytes) {
  const std::string path = dir + "/damaged.bin";
  writeBytes(path, bytes);
  try {
    (void)dem::World::readCheckpoint(path).stateHash();
    return true;
  } catch (const dem::Error&) { return false; }
}

template <class T>
std::string bytesOf(T v) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  return s;
}

}  // namespace

TEST_CASE("fuzz regression: the seed checkpoint restores", "[fuzz]") {
  std::string dir = dem::test::scratchDir("fuzz-seed");
  CHECK(restores(dir, readBytes(kSeed)));
}

TEST_CASE("fuzz regression: an array count beyond the file is refused before allocating", "[fuzz]") {
  // The embedded scene's length read as 2^33: it was resized to 8 GB before the read failed.
  std::string dir = dem::test::scratchDir("fuzz-count");
  const std::string bad = readBytes(kSeed).substr(0, 8) + bytesOf<std::uint64_t>(1ull << 33) + "name = \"x\"\n";
  writeBytes(dir + "/big.bin", bad);
  CHECK_THROWS_WITH(dem::World::readCheckpoint(dir + "/big.bin"),
                    Catch::Contains("corrupt (array of 8589934592 elements"));
}

TEST_CASE("fuzz regression: a grain count beyond the file is refused before allocating", "[fuzz]") {
  // The grain count and the next id (8 and 8 in the seed) precede the columns; a count of 2^62
  // went to Particles::resize and threw std::length_error instead of dem::Error.
  std::string dir = dem::test::scratchDir("fuzz-grains");
  std::string bytes = readBytes(kSeed);
  const std::string counts = bytesOf<std::uint64_t>(8) + bytesOf<std::uint32_t>(8);
  const std::size_t at = bytes.find(counts);
  REQUIRE(at != std::string::npos);
  REQUIRE(bytes.find(counts, at + 1) == std::string::npos);
  for (std::uint64_t n : {1ull << 62, 1ull << 40, 5000ull}) {
    bytes.replace(at, 8, bytesOf(n));
    writeBytes(dir + "/grains.bin", bytes);
    CHECK_THROWS_AS(dem::World::readCheckpoint(dir + "/grains.bin"), dem::Error);
  }
}

TEST_CASE("fuzz regression: every truncation and overwrite of a checkpoint is refused by dem::Error", "[fuzz]") {
  std::string dir = dem::test::scratchDir("fuzz-sweep");
  const std::string seed = readBytes(kSeed);
  REQUIRE(seed.size() > 100);
  // Truncated at every 13th byte: each field boundary lies within a stride of a cut.
  for (std::size_t len = 0; len < seed.size(); len += 13) {
    INFO("truncated to " << len << " bytes");
    CHECK_FALSE(restores(dir, seed.substr(0, len)));
  }
  // Eight 0xff bytes at every 11th offset: counts, flags and indices become huge.
  for (std::size_t at = 8; at + 8 <= seed.size(); at += 11) {
    INFO("0xff at byte " << at);
    std::string bytes = seed;
    bytes.replace(at, 8, std::string(8, '\xff'));
    CHECK_NOTHROW(restores(dir, bytes));
  }
}

namespace {

// A fuzz input kept in tests/fuzz/corpus/checkpoint: readCheckpoint must refuse it, with
// a message containing `why`.
void refusesCorpusInput(const std::string& name, const std::string& why) {
  const std::string bytes = dem::test::sourceFile("tests/fuzz/corpus/checkpoint/" + name);
  REQUIRE(!bytes.empty());
  const std::string path = dem::test::scratchDir("fuzz-corpus") + "/" + name;
  writeBytes(path, bytes);
  CHECK_THROWS_WITH(dem::World::readCheckpoint(path), Catch::Contains(why));
}

}  // namespace

TEST_CASE("fuzz regression: a checkpoint whose wall slip columns are cut is refused", "[fuzz]") {
  // Found stepping a restored world: wsx kept its length, wsy and wsz were cut to nothing, and
  // the first rebuild read them.
  refusesCorpusInput("cut_wall_slip.bin", "history does not match");
}

TEST_CASE("fuzz regression: a checkpoint that claims 4e9 ids handed out is refused without a flag per id", "[fuzz]") {
  // Found reading a damaged checkpoint: the check that each id is held once allocated a flag
  // for every id handed out (4 GiB here) before the layout was found corrupt. The fuzz run
  // replays the input first, under its 2 GiB limit.
  refusesCorpusInput("huge_id_count.bin", "checkpoint is corrupt (neighbour blocks)");
}

TEST_CASE("fuzz regression: a checkpoint whose emitter placed a negative count of batches is refused", "[fuzz]") {
  // Found stepping a restored world: the next batch's tag came out below the 16-bit range and
  // Particles::add's assertion fired.
  refusesCorpusInput("negative_batches.bin", "emitter[0] placed");
}

TEST_CASE("fuzz regression: the exact wall-force sum saturates at 2^62 N instead of overflowing", "[fuzz]") {
  // Found stepping a restored world whose overlaps made wall forces of 1e30 N: two terms
  // clamped to 2^62 N overflowed the 128-bit sum (tests/fuzz/corpus/checkpoint/huge_wall_force.bin).
  constexpr double kMost = 4.611686018427387904e18;  // 2^62
  dem::ExactSum s;
  for (int k = 0; k < 4; ++k) s.add(1e30);
  CHECK(s.value() == kMost);
  for (int k = 0; k < 9; ++k) s.add(-1e30);
  CHECK(s.value() == -kMost);
  dem::ExactSum small;  // ordinary forces stay exact to 2^-64 N, in any order
  small.add(1.5);
  small.add(-0.25);
  CHECK(small.value() == 1.25);
}

TEST_CASE("exact sum: a term counts v * 2^64 truncated toward zero as the 128-bit conversion does", "[fuzz]") {
  // The term is split into two 64-bit conversions (ExactSum::units); the sums' bits, and so
  // the wall-force totals in checkpoints, must be those of the one 128-bit conversion. Random
  // magnitudes from 2^-80 to 2^62 of both signs, and the edges: zero, the unit 2^-64, half a
  // unit, just below a whole newton, 2^62.
  using Fixed = dem::ExactSum::Fixed;
  auto expected = [](double v) { return static_cast<Fixed>(v * 18446744073709551616.0); };
  std::vector<double> values = {
      0.0, -0.0, 0x1p-64, -0x1p-64, 0x1p-65,       -0x1p-65,       1.0 - 0x1p-53, -(1.0 - 0x1p-53),
      1.0, -1.0, 0x1p62,  -0x1p62,  3.0 * 0x1p-66, 12345.678901234};
  std::uint64_t state = 0x9e3779b97f4a7c15ull;
  for (int k = 0; k < 100000; ++k) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const double mantissa = 1.0 + static_cast<double>(state >> 12) * 0x1p-52;
    const int exponent = static_cast<int>((state >> 4) % 143) - 80;  // -80 .. 62
    values.push_back(std::ldexp(mantissa, exponent) * ((state & 1) != 0 ? -1.0 : 1.0) * 0.5);
  }
  std::size_t wrong = 0;
  for (const double v : values) {
    dem::ExactSum s;
    s.add(v);
    dem::ExactSum chunk;
    chunk.addChunkTerm(std::clamp(v, -0x1p36, 0x1p36));
    wrong += s.fixed != expected(v) || chunk.fixed != expected(std::clamp(v, -0x1p36, 0x1p36));
  }
  CHECK(wrong == 0);
  dem::ExactSum nan;
  nan.add(std::numeric_limits<double>::quiet_NaN());
  CHECK(nan.fixed == 0);
}

TEST_CASE("fuzz regression: a world with no grains yet hashes, steps and checkpoints", "[fuzz]") {
  // The hash of an empty world copied zero bytes from an empty vector's null pointer (UBSan).
  const std::string text = R"(
[simulation]
[grain]
restitution = 0.5
[[emitter]]
min = [0, 0, 0]
max = [0.02, 0.02, 0.02]
radius = 0.004
start = 0.01
)";
  dem::World empty(dem::parseScene(text, "late-fill"));
  REQUIRE(empty.particles().size() == 0);
  const std::uint64_t before = empty.stateHash();
  CHECK(dem::World(dem::parseScene(text, "late-fill")).stateHash() == before);
  const std::string dir = dem::test::scratchDir("fuzz-empty");
  empty.writeCheckpoint(dir + "/empty.bin");
  CHECK(dem::World::readCheckpoint(dir + "/empty.bin").stateHash() == before);
  empty.advanceTo(0.02);  // the emitter's batch arrives at 0.01
  CHECK(empty.particles().size() > 0);
  CHECK(empty.stateHash() != before);
}
