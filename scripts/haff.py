#!/usr/bin/env python3
"""Haff's law for a freely cooling granular gas: fits the cooling time tau to a run's
series.csv and prints it beside kinetic theory's.

  scripts/haff.py SCENE.toml OUT/series.csv [--restitution E] [--from T1] [--span S]

From T1 (default 0.3 s: the speeds have spread into Maxwell-Boltzmann's) the temperature T
(2/3 of the mean kinetic energy a grain) should fall as T1 / (1 + (t - T1) / tau)^2, so
sqrt(T1 / T) - 1 is a line through 0 of slope 1 / tau, fitted by least squares over S times
theory's tau (default 2). Theory: tau = 6 / ((1 - e^2) omega1), omega1 = 4 chi n d^2
sqrt(pi T1 / m), the Enskog collision rate with Carnahan-Starling's chi = (1 - phi / 2) /
(1 - phi)^3. The scene gives d (the emitter's radius), the density, e and the volume (its
periodic box); the series gives the grains. Prints one line: e, phi, tau fitted, tau theory,
and the worst departure of sqrt(T1 / T) from the line.
"""
import argparse
import csv
import math
import sys
import tomllib


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("series")
    ap.add_argument("--restitution", type=float, help="the run's grain.restitution, if set on the command line")
    ap.add_argument("--from", dest="t1", type=float, default=0.3, help="start of the fit, s (default 0.3)")
    ap.add_argument("--span", type=float, default=2.0, help="fit over this many theory taus (default 2)")
    a = ap.parse_args()
    with open(a.scene, "rb") as f:
        scene = tomllib.load(f)
    sim = scene.get("simulation", {})
    try:
        box = [sim[f"periodic_{k}"] for k in "xyz"]
        d = 2.0 * scene["emitter"][0]["radius"]
    except (KeyError, IndexError) as e:
        sys.exit(f"haff.py: {a.scene} needs periodic_x, _y, _z and an emitter with one radius ({e} missing)")
    volume = math.prod(hi - lo for lo, hi in box)
    density = scene.get("grain", {}).get("density", 1000.0)
    e = a.restitution if a.restitution is not None else scene.get("grain", {}).get("restitution", 0.5)
    mass = density * math.pi / 6.0 * d**3

    rows = []
    with open(a.series) as f:
        for r in csv.DictReader(f):
            rows.append((float(r["time_s"]), int(r["particles"]), float(r["kinetic_energy_J"])))
    if not rows:
        sys.exit(f"haff.py: {a.series} has no rows")
    after = [r for r in rows if r[0] >= a.t1]
    if not after:
        sys.exit(f"haff.py: {a.series} ends at {rows[-1][0]} s, before --from {a.t1}")
    t1, n_grains, k1 = after[0]
    temp = lambda k: 2.0 / 3.0 * k / n_grains
    T1 = temp(k1)
    n = n_grains / volume
    phi = n * math.pi / 6.0 * d**3
    chi = (1.0 - 0.5 * phi) / (1.0 - phi) ** 3
    omega1 = 4.0 * chi * n * d * d * math.sqrt(math.pi * T1 / mass)
    tau = 6.0 / ((1.0 - e * e) * omega1)
    pts = [(t - t1, math.sqrt(T1 / temp(k)) - 1.0) for t, _, k in after if 0 < t - t1 <= a.span * tau and k > 0]
    if len(pts) < 3:
        sys.exit(f"haff.py: fewer than 3 samples within {a.span} tau = {a.span * tau:.3g} s of {t1} s")
    sxy = sum(x * y for x, y in pts)
    sxx = sum(x * x for x, y in pts)
    fitted = sxx / sxy
    worst = max(abs(y - x / fitted) / (1.0 + x / fitted) for x, y in pts)
    print(f"e {e:g}  phi {phi:.3f}  tau fitted {fitted:.3f} s  theory {tau:.3f} s  "
          f"({100 * (fitted / tau - 1):+.1f} %)  worst departure {100 * worst:.1f} %")


if __name__ == "__main__":
    main()
