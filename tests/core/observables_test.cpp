// core/analysis/observables: the discharge curve, residence times and a flow's errors, on
// hand-made exit lists and observables.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "core/analysis/observables.hpp"

using namespace dem;

TEST_CASE("accuracy probe: the discharge curve counts grains whose exit time is at or before each sample time",
          "[accuracy]") {
  const std::vector<ExitRecord> exits = {
      {0, 0, 0.30, 0, 0}, {1, 0, 0.10, 0, 0}, {2, 1, 0.20, 0, 0}, {3, 1, 0.20, 0, 0}};
  CHECK(dischargeCurve(exits, {0.0, 0.1, 0.15, 0.2, 0.5}) == std::vector<std::size_t>{0, 1, 1, 3, 4});
  CHECK(dischargeCurve({}, {0.0, 1.0}) == std::vector<std::size_t>{0, 0});
}

TEST_CASE("accuracy probe: residence times per batch are exit time minus the batch's fill time, per batch and pooled",
          "[accuracy]") {
  EmitterSpec e;
  e.batches = 3;
  e.start = 0.5;
  e.interval = 0.25;
  e.firstTag = 2;  // tags 2, 3, 4 filled at 0.5, 0.75, 1.0 s
  const std::vector<EmitterSpec> emitters = {e};
  CHECK(fillTime(emitters, 4) == Approx(1.0));
  CHECK(std::isnan(fillTime(emitters, 5)));
  const std::vector<ExitRecord> exits = {{0, 2, 1.5, 0, 0}, {1, 4, 1.5, 0, 0}, {2, 2, 1.7, 0, 0}, {3, 9, 2.0, 0, 0}};
  const Residence r = residenceTimes(exits, emitters);
  REQUIRE(r.batches.size() == 2);
  CHECK(r.batches[0].tag == 2);
  CHECK(r.batches[0].count == 2);
  CHECK(r.batches[0].mean == Approx(1.1));
  CHECK(r.batches[0].stddev == Approx(0.1));
  CHECK(r.batches[1].tag == 4);
  CHECK(r.batches[1].count == 1);
  CHECK(r.batches[1].mean == Approx(0.5));
  CHECK(r.batches[1].stddev == 0.0);
  CHECK(r.all.count == 3);
  CHECK(r.all.mean == Approx(0.9));
  CHECK(r.all.stddev == Approx(std::sqrt((0.01 + 0.09 + 0.16) / 3.0)));
  CHECK(r.unmatched == 1);  // tag 9: no emitter made it
}

TEST_CASE("accuracy probe: the discharge error is the largest count difference over the reference's final count",
          "[accuracy]") {
  FlowObservables ref, v;
  ref.discharged = {0, 2, 10};
  v.discharged = {0, 4, 9};
  ref.bedHeight = 0.2;
  v.bedHeight = 0.21;
  ref.fifo = 0.9;
  v.fifo = 0.75;
  v.lacey = 0.3;  // the reference's is unmeasured (NaN)
  const std::vector<ObservableError> e = flowErrors(v, ref);
  REQUIRE(e.size() == 8);
  CHECK(e[0].name == "discharge");
  CHECK(e[0].value == Approx(0.2));
  CHECK(std::isnan(e[1].value));  // no exits: no residence time to compare
  CHECK(e[3].name == "bed_height");
  CHECK(e[3].value == Approx(0.05));
  // The indices are fractions already: their errors are absolute differences.
  CHECK(e[6].name == "fifo");
  CHECK(e[6].value == Approx(0.15));
  CHECK(e[7].name == "mixing");
  CHECK(std::isnan(e[7].value));
  CHECK(relativeError(0.0, 0.0) == 0.0);
  CHECK(std::isnan(relativeError(1.0, 0.0)));
}
