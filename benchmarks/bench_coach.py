"""Coach benchmarks: one nonlinear run over 1 km at 160 km/h, and the
frequency-domain path.

Run: python benchmarks/bench_coach.py [--repeat N]
Each row is the median of N repeats, built from scratch every time (model
build, solve and read-out of the results included).
"""

import argparse

from timing import SPEED, kilometre_case, timed

from railride.vehicle.exudyn.simulation import simulate
from railride.vehicle.linear.frequency_domain import acceleration_spectrum
from railride.vehicle.parameters import REFERENCE_COACH
from railride.vehicle.secondary import SecondarySuspension


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    profile, duration = kilometre_case()
    rows = []
    for variant, step in (("nonlinear", 4e-3), ("nonlinear", 2e-3),
                          ("linear", 4e-3)):
        secondary = SecondarySuspension(variant)
        wall, _ = timed(lambda s=secondary, h=step: simulate(
            REFERENCE_COACH, s, profile, SPEED, duration, time_step=h,
            output_step=4e-3), args.repeat)
        rows.append((f"{variant}, 1 km at 160 km/h ({duration:.1f} s), h = "
                     f"{step * 1e3:g} ms",
                     f"{wall:.3f} s wall, real-time factor {duration / wall:.0f}, "
                     f"{wall / (duration / step) * 1e6:.1f} us/step"))
    for linearisation in ("fixed", "spectral"):
        wall, _ = timed(lambda m=linearisation: acceleration_spectrum(
            REFERENCE_COACH, SecondarySuspension("nonlinear"), "ore-b176-low", SPEED,
            linearisation=m), args.repeat)
        rows.append((f"frequency domain, {linearisation} linearisation: PSD + rms, "
                     "3 points", f"{wall * 1e3:.2f} ms"))
    width = max(len(r[0]) for r in rows)
    print(f"{'benchmark':<{width}}  result (median of {args.repeat})")
    for name, value in rows:
        print(f"{name:<{width}}  {value}")


if __name__ == "__main__":
    main()
