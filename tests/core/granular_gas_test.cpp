// A granular gas: the emitter's random speeds (every grain at the given speed, directions
// uniform on the sphere or the circle), and a freely cooling gas against Haff's law with
// kinetic theory's cooling time.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;

namespace {

// m^3 grains of diameter 1 cm on a jittered cubic lattice of pitch 1.66 d that fills the cube
// periodic on every axis (solid fraction 0.114), no gravity, frictionless, at `speed` in random
// directions; contacts of `tc` seconds at restitution e.
std::string gas(int m, double speed, double e, double tc) {
  const double r = 0.005, pitch = 1.66 * 2 * r, L = m * pitch;
  const double mass = 1000.0 * 4.0 / 3.0 * M_PI * r * r * r;
  const double k = M_PI * M_PI * (0.5 * mass) / (tc * tc);  // linear law: t_c = pi sqrt(m_eff / k)
  return fmt::format(R"(
[simulation]
gravity = [0, 0, 0]
skin = 0.005
periodic_x = [0, {0}]
periodic_y = [0, {0}]
periodic_z = [0, {0}]
[grain]
density = 1000.0
kn = {1}
ks = {1}
restitution = {2}
friction = 0.0
[[emitter]]
min = [0, 0, 0]
max = [{0}, {0}, {0}]
radius = {3}
spacing = 1.66
jitter = 0.3
random_speed = {4}
)",
                     L, k, e, r, speed);
}

}  // namespace

TEST_CASE("the emitter's random speed gives each grain that speed in directions spread evenly", "[gas]") {
  for (int dimension : {3, 2}) {
    std::string text = gas(10, 0.3, 0.9, 1e-3);
    if (dimension == 2) {
      text.replace(text.find("periodic_z"), text.find('\n', text.find("periodic_z")) - text.find("periodic_z"),
                   "dimension = 2");
    }
    World w(parseScene(text, "gas"));
    w.step();  // the emitter fills at t = 0
    const Particles& p = w.particles();
    const double n = static_cast<double>(p.size());
    REQUIRE(p.size() == (dimension == 3 ? 1000u : 100u));
    double mean[3] = {0, 0, 0}, square[3] = {0, 0, 0}, worst = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double v[3] = {p.vx[i], p.vy[i], p.vz[i]};
      worst = std::max(worst, std::abs(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) - 0.3));
      for (int a = 0; a < 3; ++a) {
        mean[a] += v[a] / n;
        square[a] += v[a] * v[a] / n;
      }
    }
    INFO(dimension << "D: mean " << mean[0] << ", " << mean[1] << ", " << mean[2] << "; squares " << square[0] << ", "
                   << square[1] << ", " << square[2]);
    // One step of free flight at most changes a speed by a contact's push (none yet: the
    // sites are 0.66 d apart).
    CHECK(worst < 1e-12);
    // Even directions: each component averages 0 and shares v^2 equally, to sampling error
    // (the mean's standard error is 0.3 / sqrt(3 n); the squares' about 0.09 / D sqrt(n / 2)).
    const double share = 0.09 / dimension;
    for (int a = 0; a < dimension; ++a) {
      CHECK(std::abs(mean[a]) < 4.0 * 0.3 / std::sqrt(3.0 * n));
      CHECK(std::abs(square[a] - share) < 4.0 * share * std::sqrt(2.0 / n) * 1.5);
    }
    if (dimension == 2) CHECK(square[2] == 0.0);
  }
}

TEST_CASE("a freely cooling granular gas follows Haff's law with kinetic theory's time", "[gas][physics]") {
  // 1000 grains, e = 0.9, contacts of 1 ms against ~25 ms between a grain's collisions. From
  // t1 = 0.3 s (the speeds have spread into Maxwell-Boltzmann's by then) the temperature should
  // fall as T1 / (1 + (t - t1) / tau)^2 with tau = 6 / ((1 - e^2) omega1), omega1 = 4 chi n d^2
  // sqrt(pi T1 / m) the Enskog collision rate (chi: Carnahan-Starling's contact value). So
  // sqrt(T1 / T) - 1 should be a straight line through 0 of slope 1 / tau.
  const double e = 0.9, d = 0.01, L = 10 * 1.66 * d;
  World w(parseScene(gas(10, 0.3, e, 1e-3), "gas"));
  const double mass = 1000.0 * M_PI / 6.0 * d * d * d;
  const double n = 1000.0 / (L * L * L), phi = n * M_PI / 6.0 * d * d * d;
  const double chi = (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3);
  auto temperature = [&] { return 2.0 / 3.0 * w.diagnostics().kineticEnergy / 1000.0; };  // (3/2) T a grain
  while (w.time() < 0.3) w.step();
  const double t1 = w.time(), T1 = temperature();
  const double omega1 = 4.0 * chi * n * d * d * std::sqrt(M_PI * T1 / mass);
  const double tau = 6.0 / ((1.0 - e * e) * omega1);
  // Least squares through the origin over samples every 0.1 s to t1 + 2 s (about 2 tau).
  double sxy = 0, sxx = 0, worst = 0;
  std::vector<std::pair<double, double>> samples;
  for (int k = 1; k <= 20; ++k) {
    while (w.time() < t1 + 0.1 * k) w.step();
    const double x = w.time() - t1, y = std::sqrt(T1 / temperature()) - 1.0;
    samples.emplace_back(x, y);
    sxy += x * y;
    sxx += x * x;
  }
  const double fitted = sxx / sxy;
  for (const auto& [x, y] : samples) worst = std::max(worst, std::abs(y - x / fitted) / (1.0 + x / fitted));
  INFO("phi " << phi << ", chi " << chi << ", omega1 " << omega1 << " /s: tau " << tau << " s, fitted " << fitted
              << " s; worst departure from the line " << worst);
  CHECK(fitted == Approx(tau).epsilon(0.05));
  CHECK(worst < 0.02);
}
