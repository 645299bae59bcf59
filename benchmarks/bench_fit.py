"""Element identification: 20 harmonic tests, from their loops and from records.

Run: python benchmarks/bench_fit.py [--repeat N] [--realisations M]

The tests: 5 amplitudes (0.3-30 mm) x 4 frequencies (0.5-8 Hz), records of
5 cycles at 100 samples per cycle with 0.5 % force noise, synthesised from
the paper's reference set. Times (median of N, the defaults of ``railride
fit``: 12 starts, 200 bootstrap replicates):

- "from loops": the closed form on the S and D of the stabilised loops
  (the records measured first, included in the time);
- "from records": the same, then the law on the recorded force.

- "cycling rig": the same records cut from runs of 30 cycles (the first 25
  dropped, as a rig that cycled before it recorded leaves them), fitted
  from rest and with ``start="auto"``, which starts the law on the loop
  where the dropped cycles say so (the warm-up cycles cost time).

Then the recovery table (truth, estimate, 95 % interval per parameter) of
one realisation, and the coverage of the 95 % intervals over M seeded
noisy realisations of the records, from rest and from a cycling rig.
"""

import argparse
from dataclasses import replace

from timing import timed

from railride.suspension import DUMITRIU2016_REFERENCE
from railride.suspension.identification import (
    identify,
    measure_record,
    synthesise_records,
)

TESTS = [(a * 1e-3, f) for a in (0.3, 1, 3, 10, 30) for f in (0.5, 2, 4, 8)]


def records(seed, dropped=0):
    """The 20 records of one seed; from cycle ``dropped`` of a longer run."""
    out = synthesise_records(DUMITRIU2016_REFERENCE, TESTS, cycles=5 + dropped,
                             samples_per_cycle=100, noise=0.005, preload=5e3,
                             seed=seed)
    return [replace(r, time=r.time[keep], displacement=r.displacement[keep],
                    force=r.force[keep])
            for r in out for keep in [r.time >= dropped / r.frequency - 1e-12]]


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--realisations", type=int, default=40)
    args = parser.parse_args()
    data = records(0)

    def from_loops():
        return identify([measure_record(r) for r in data], method="closed-form")

    def from_records():
        return identify(data)

    print(f"{len(TESTS)} tests, {sum(r.time.size for r in data)} samples; "
          f"median of {args.repeat}")
    loops_time, _ = timed(from_loops, args.repeat)
    records_time, result = timed(from_records, args.repeat)
    print(f"  from loops (closed form):     {loops_time:6.2f} s")
    print(f"  from records (then the law):  {records_time:6.2f} s")
    cycled = records(0, dropped=25)
    for start in ("rest", "auto"):
        cycled_time, fit = timed(lambda s=start: identify(cycled, start=s), args.repeat)
        states = sorted(set(fit.initial_states))
        print(f"  cycling rig, start={start + ':':<6}       {cycled_time:6.2f} s "
              f"(initial states: {', '.join(states)}; ratio to the records from "
              f"rest {cycled_time / records_time:.2f})")

    truth = DUMITRIU2016_REFERENCE.as_dict()
    print("\nrecovery, one realisation (seed 0)")
    print(f"{'parameter':<9} {'truth':>11} {'estimate':>11} {'95 % interval':>25} "
          f"{'bootstrap 95 %':>25}")
    for e in result.estimates:
        print(f"{e.name:<9} {truth[e.name]:11.5g} {e.value:11.5g} "
              f"{e.lower:12.5g}-{e.upper:<12.5g} "
              f"{e.bootstrap_lower:12.5g}-{e.bootstrap_upper:<12.5g}")

    cases = {"records from rest": (0, "auto"), "cycling rig, start=rest": (25, "rest"),
             "cycling rig, start=auto": (25, "auto")}
    hits = {case: dict.fromkeys(truth, 0) for case in cases}
    for seed in range(1, args.realisations + 1):
        for case, (dropped, start) in cases.items():
            fit = identify(records(seed, dropped), bootstrap=0, starts=3, seed=seed,
                           start=start)
            for e in fit.estimates:
                hits[case][e.name] += e.lower <= truth[e.name] <= e.upper
    n = args.realisations
    print(f"\ncoverage of the 95 % intervals over {n} realisations")
    print(f"  {'':<8} " + " ".join(f"{case:>24}" for case in cases))
    for name in truth:
        print(f"  {name:<8} " + " ".join(
            f"{hits[case][name]:>14}/{n} = {100 * hits[case][name] / n:3.0f} %"
            for case in cases))


if __name__ == "__main__":
    main()
