// `dem accuracy` end to end: a two-grain impact, the small dryer, refused arguments. The
// observables' own counting is tested in tests/core/observables_test.cpp.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/analysis/observables.hpp"
#include "support/helpers.hpp"

using namespace dem;
using dem::test::runDem;

namespace {

/// The number after `key` in text (from position `from`); NaN when the key is absent or null.
double numberAfter(const std::string& text, const std::string& key, std::size_t from = 0) {
  const std::size_t at = text.find(key, from);
  if (at == std::string::npos) return std::nan("");
  const char* start = text.c_str() + at + key.size();
  char* end = nullptr;
  const double v = std::strtod(start, &end);
  return end == start ? std::nan("") : v;
}

/// The line of `dem accuracy --json` output that holds the run with this knob and value (each
/// run is printed on a line of its own); empty when there is none.
std::string runLine(const std::string& json, const std::string& knob, const std::string& value) {
  const std::string key = "\"knob\": \"" + knob + "\", \"value\": \"" + value + "\"";
  const std::size_t at = json.find(key);
  if (at == std::string::npos) return {};
  const std::size_t begin = json.rfind('\n', at) + 1, end = json.find('\n', at);
  return json.substr(begin, end - begin);
}

/// Two equal grains meeting head-on at 1 m/s, no gravity, asked restitution 0.5.
std::string pairScene() {
  return R"(name = "pair"
[simulation]
gravity = [0, 0, 0]
until = 0.2
[grain]
kn = 5.5e5
restitution = 0.5
[[particle]]
position = [0, 0, 0]
velocity = [0.5, 0, 0]
radius = 0.005
[[particle]]
position = [0.0102, 0, 0]
velocity = [-0.5, 0, 0]
radius = 0.005
)";
}

}  // namespace

TEST_CASE("dem accuracy on a two-grain impact: softening scales dt by its root, the reference gets the asked e",
          "[accuracy][cli]") {
  const std::string dir = dem::test::scratchDir("accuracy-impact");
  const std::string scene = dir + "/pair.toml";
  std::ofstream(scene) << pairScene();
  const bool gnuplot = std::system("command -v gnuplot > /dev/null 2>&1") == 0;
  const std::string plot = gnuplot ? " --plot " + dir + "/pair.png" : "";
  auto r = runDem("accuracy " + scene + " --vary softening=1,10 --json --csv " + dir + "/pair.csv" + plot);
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  CHECK(r.output.find("\"kind\": \"impact\"") != std::string::npos);
  const std::string one = runLine(r.output, "softening", "1"), ten = runLine(r.output, "softening", "10");
  REQUIRE(!one.empty());
  REQUIRE(!ten.empty());
  // Same steps per contact: dt grows with the contact time, sqrt(10), and the same simulated
  // time takes sqrt(10) times fewer steps (what the speed-up is made of, without timing it).
  CHECK(numberAfter(ten, "\"dt\": ") / numberAfter(one, "\"dt\": ") == Approx(std::sqrt(10.0)).epsilon(0.01));
  CHECK(numberAfter(one, "\"steps\": ") / numberAfter(ten, "\"steps\": ") == Approx(std::sqrt(10.0)).epsilon(0.01));
  // The measured contact lasts sqrt(10) times longer at a tenth of the stiffness (linear law:
  // t_c = pi sqrt(m* / k)).
  const double tcOne = numberAfter(one, "\"contact_time\": ", one.find("\"observables\""));
  const double tcTen = numberAfter(ten, "\"contact_time\": ", ten.find("\"observables\""));
  CHECK(tcTen / tcOne == Approx(std::sqrt(10.0)).epsilon(0.01));
  // The reference (t_c / 25) gives the asked restitution within 1 %, and its contact lasts as
  // long as Eq. 3 says.
  const std::string ref = runLine(r.output, "reference", "");
  REQUIRE(!ref.empty());
  const std::size_t obs = ref.find("\"observables\"");
  const double e = numberAfter(ref, "\"restitution\": ", obs), asked = numberAfter(ref, "\"asked_restitution\": ", obs);
  CHECK(asked == Approx(0.5));
  CHECK(e == Approx(asked).epsilon(0.01));
  CHECK(numberAfter(ref, "\"contact_time\": ", obs) ==
        Approx(numberAfter(ref, "\"closed_contact_time\": ", obs)).epsilon(0.01));
  // Errors against the reference and the closed forms, by name, and what they must be: the
  // softened contact is sqrt(10) times the reference's (error sqrt(10) - 1) and still matches
  // its own closed form; the reference has no errors against itself.
  for (const char* key :
       {"\"errors\": {\"restitution\": ", "\"contact_time\": ", "\"peak_overlap\": ", "\"closed_form_errors\": "})
    CHECK(ten.find(key) != std::string::npos);
  const std::size_t errs = ten.find("\"errors\": {"), closed = ten.find("\"closed_form_errors\": {");
  CHECK(numberAfter(ten, "\"contact_time\": ", errs) == Approx(std::sqrt(10.0) - 1.0).epsilon(0.01));
  CHECK(numberAfter(ten, "\"contact_time\": ", closed) < 0.01);
  for (const char* key : {"\"restitution\": ", "\"peak_overlap\": "}) {
    INFO(key);
    CHECK(numberAfter(ten, key, errs) >= 0.0);
    CHECK(numberAfter(ten, key, closed) >= 0.0);
  }
  CHECK(ref.find("\"errors\"") == std::string::npos);
  CHECK(numberAfter(ref, "\"restitution\": ", ref.find("\"closed_form_errors\"")) < 0.01);
  // The CSV holds the reference, the scene as written and the two rows.
  std::ifstream csv(dir + "/pair.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  CHECK(lines == 5);
  if (gnuplot) {
    std::ifstream png(dir + "/pair.png", std::ios::binary);
    char magic[4] = {};
    png.read(magic, 4);
    CHECK(std::string(magic + 1, 3) == "PNG");
  }
}

TEST_CASE("dem accuracy on the small dryer: discharge and residence errors, softening pays", "[accuracy][cli]") {
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml";
  auto r = runDem("accuracy " + scene + " --until 0.3 --vary softening=1,10 --json");
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  CHECK(r.output.find("\"kind\": \"flow\"") != std::string::npos);
  CHECK(numberAfter(r.output, "\"until\": ") == Approx(0.3));
  const std::string one = runLine(r.output, "softening", "1"), ten = runLine(r.output, "softening", "10");
  const std::string base = runLine(r.output, "as_written", "");
  REQUIRE(!one.empty());
  REQUIRE(!ten.empty());
  REQUIRE(!base.empty());
  CHECK(numberAfter(ten, "\"dt\": ") / numberAfter(one, "\"dt\": ") == Approx(std::sqrt(10.0)).epsilon(0.01));
  // Softening pays: the same 0.3 s in sqrt(10) times fewer steps (counted, not timed).
  CHECK(numberAfter(one, "\"steps\": ") / numberAfter(ten, "\"steps\": ") == Approx(std::sqrt(10.0)).epsilon(0.01));
  // Softening 1 is the scene as written: the same steps and the same errors.
  CHECK(numberAfter(one, "\"steps\": ") == numberAfter(base, "\"steps\": "));
  CHECK(numberAfter(one, "\"discharge\": ", one.find("\"errors\"")) ==
        numberAfter(base, "\"discharge\": ", base.find("\"errors\"")));
  CHECK(numberAfter(one, "\"fifo\": ", one.find("\"errors\"")) ==
        numberAfter(base, "\"fifo\": ", base.find("\"errors\"")));
  // The reference discharged grains by 0.3 s, so the flow's errors are all formed.
  const std::string ref = runLine(r.output, "reference", "");
  REQUIRE(!ref.empty());
  CHECK(ref.find("\"errors\"") == std::string::npos);  // none against itself
  const double discharged = numberAfter(ref, "\"discharged\": ");
  CHECK(discharged > 0);
  // The scene emits two batches of 150: no more can leave, or be in the world.
  CHECK(discharged <= 300);
  CHECK(numberAfter(ref, "\"grains\": ") <= 300);
  // The discharge curve never falls and ends at the discharged count.
  {
    const std::size_t open = ref.find('[', ref.find("\"discharge_curve\": ")), close = ref.find(']', open);
    REQUIRE(close != std::string::npos);
    std::vector<double> curve;
    const char* at = ref.c_str() + open + 1;
    while (at < ref.c_str() + close) {
      char* end = nullptr;
      curve.push_back(std::strtod(at, &end));
      at = end + 1;  // past the comma
    }
    REQUIRE(curve.size() >= 10);  // at least ten samples over the run
    CHECK(std::is_sorted(curve.begin(), curve.end()));
    CHECK(curve.back() == discharged);
  }
  // Every residence time is an exit of a grain whose batch filled within the run, so there are
  // some, no more than the exits, and their mean lies within the 0.3 s run (the first batch
  // fills at t = 0 and its grains leave at about 0.27 s).
  const double residenceCount = numberAfter(ref, "\"residence_count\": ");
  CHECK(residenceCount > 0);
  CHECK(residenceCount <= discharged);
  const double residenceMean = numberAfter(ref, "\"residence_mean\": "),
               residenceSpread = numberAfter(ref, "\"residence_spread\": ");
  CHECK(residenceMean > 0.2);
  CHECK(residenceMean <= 0.3);
  CHECK(residenceSpread >= 0.0);
  CHECK(residenceSpread < residenceMean);
  // Both batches left by 0.3 s, mostly in order (gamma near 1, never below -1), and the halves
  // fixed at the release (0.2 s) have begun to mix (Lacey between segregated 0 and random 1).
  const double fifo = numberAfter(ref, "\"fifo\": "), lacey = numberAfter(ref, "\"lacey\": ");
  CHECK(fifo > 0.3);
  CHECK(fifo <= 1.0);
  CHECK(lacey > 0.0);
  CHECK(lacey < 1.0);
  for (const char* key : {"\"discharge\": ", "\"residence_mean\": ", "\"residence_spread\": ", "\"bed_height\": ",
                          "\"max_overlap\": ", "\"kinetic_energy\": ", "\"fifo\": ", "\"mixing\": "}) {
    INFO(key);
    CHECK(std::isfinite(numberAfter(ten, key, ten.find("\"errors\""))));
    CHECK(numberAfter(ten, key, ten.find("\"errors\"")) >= 0.0);
  }
}

TEST_CASE("dem accuracy checks its arguments before running: one line, exit 2, nothing written", "[accuracy][cli]") {
  const std::string dir = dem::test::scratchDir("accuracy-usage");
  const std::string scene = dir + "/pair.toml";
  std::ofstream(scene) << pairScene();
  const std::string csv = dir + "/out.csv";
  auto count = [](const std::string& s) { return std::count(s.begin(), s.end(), '\n'); };
  auto knob = runDem("accuracy " + scene + " --vary stiffness=2 --csv " + csv);
  CHECK(knob.exitCode == 2);
  CHECK(knob.output.find("stiffness") != std::string::npos);
  CHECK(count(knob.output) == 1);
  auto value = runDem("accuracy " + scene + " --vary softening=0.5 --csv " + csv);
  CHECK(value.exitCode == 2);
  CHECK(value.output.find("softening") != std::string::npos);
  CHECK(count(value.output) == 1);
  auto until = runDem("accuracy " + scene + " --until 0 --csv " + csv);
  CHECK(until.exitCode == 2);
  CHECK(until.output.find("--until") != std::string::npos);
  auto form = runDem("accuracy " + scene + " --vary softening");
  CHECK(form.exitCode == 2);
  auto plot = runDem("accuracy " + scene + " --plot " + dir + "/plot.txt");
  CHECK(plot.exitCode == 2);
  CHECK(plot.output.find(".png") != std::string::npos);
  CHECK_FALSE(std::ifstream(csv).good());
}

TEST_CASE("dem accuracy refuses a --csv it cannot write before running: exit 1, nothing left behind",
          "[accuracy][cli]") {
  const std::string dir = dem::test::scratchDir("accuracy-output");
  const std::string scene = dir + "/pair.toml";
  std::ofstream(scene) << pairScene();
  auto folder = runDem("accuracy " + scene + " --csv " + dir);
  CHECK(folder.exitCode == 1);
  CHECK(folder.output.find("is a folder") != std::string::npos);
  auto missing = runDem("accuracy " + scene + " --csv " + dir + "/missing/out.csv");
  CHECK(missing.exitCode == 1);
  CHECK(missing.output.find("does not exist") != std::string::npos);
  // /proc takes no new files, though access(W_OK) says yes to root: a real probe says no.
  auto proc = runDem("accuracy " + scene + " --csv /proc/dem-accuracy.csv");
  CHECK(proc.exitCode == 1);
  CHECK(proc.output.find("not writable") != std::string::npos);
  // A writable folder is probed with a file of its own, which is gone again when a later
  // check (here an unknown knob) stops the command.
  auto probed = runDem("accuracy " + scene + " --vary stiffness=2 --csv " + dir + "/out.csv");
  CHECK(probed.exitCode == 2);
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entries += e.path().filename() != "pair.toml";
  CHECK(entries == 0);
}
