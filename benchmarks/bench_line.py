"""A whole line at bounded memory: scenarios/line_survey.toml at 10, 50, 100 km.

Run: python benchmarks/bench_line.py [--lengths 10 50 100] [--segment 60]

Each length runs ``railride run`` of the shipped line survey with its
distance changed, in a fresh interpreter (``/usr/bin/time`` style: the
child's own peak resident set from ``/usr/bin/time -f %M``), and reads the run's own
``metrics.json`` for the solver's wall time, then solves the same segments
in this process and drops them (the simulation alone). Prints, per length:
peak memory [MB], wall time of the command and of its run [s], the solver's
share [s], the bare simulation [s], the ratios to it, the output [MB] and
the bytes of ``timeseries.h5`` per output sample. The
issue's targets: memory under 500 MB and flat in the length; wall within 1.3
times the solver (of the run itself; the command adds the interpreter's
start); output under 150 MB at 100 km.
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path


def run_length(km: float, segment: float, folder: Path) -> dict:
    source = (resources.files("railride.scenarios") / "line_survey.toml").read_text()
    text = source.replace('distance = "100 km"', f'distance = "{km:g} km"').replace(
        'segment = "60 s"', f'segment = "{segment:g} s"')
    path = folder / f"line_{km:g}.toml"
    path.write_text(text)
    usage = folder / f"usage_{km:g}.txt"
    start = time.perf_counter()
    subprocess.run(["/usr/bin/time", "-f", "%M", "-o", str(usage), sys.executable,
                    "-m", "railride", "run", str(path), "--results",
                    str(folder / "results"), "--run", f"km{km:g}", "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    peak = int(usage.read_text().split()[-1])  # kB: the child's own peak
    out = folder / "results" / "line_survey" / f"km{km:g}"
    metrics = json.loads((out / "metrics.json").read_text())
    samples = metrics["totals"]["duration"] / 4e-3
    return {"km": km, "peak_mb": peak / 1024,
            "wall": wall, "run_wall": metrics["wall_time"],
            "solver": metrics["simulation_time"],
            "output_mb": sum(metrics["files"].values()) / 1e6,
            "h5_per_sample": metrics["files"]["timeseries.h5"] / samples}


def bare(km: float, segment: float, folder: Path) -> float:
    """Wall time of the line's segments solved and dropped, nothing else [s]."""
    import railride
    from railride.scenarios.run.line import line_pieces
    from railride.vehicle.exudyn.simulation import simulate_segments
    from railride.vehicle.parameters import REFERENCE_COACH

    scenario = railride.load_scenario(folder / f"line_{km:g}.toml")
    (piece,), _ = line_pieces(scenario)
    speed = 160 / 3.6
    start = time.perf_counter()
    for _ in simulate_segments(REFERENCE_COACH, "nonlinear", piece.profile, speed,
                               piece.distance / speed, 2e-3, 4e-3, segment=segment):
        pass
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--lengths", type=float, nargs="+", default=[10, 50, 100])
    parser.add_argument("--segment", type=float, default=60.0, help="[s]")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for km in args.lengths:
            rows.append(run_length(km, args.segment, Path(tmp)))
            rows[-1]["bare"] = bare(km, args.segment, Path(tmp))
            print(f"done {km:g} km", file=sys.stderr)
    print(f"line_survey.toml, 160 km/h, nonlinear, 2 ms steps, {args.segment:g} s "
          "segments")
    print("run: the command's run (metrics.json wall_time); solver: its time in "
          "the segments; bare: the same segments solved and dropped, alone")
    print(f"{'km':>5} {'peak MB':>8} {'wall s':>7} {'run s':>7} {'solver s':>8} "
          f"{'bare s':>7} {'run/bare':>8} {'wall/bare':>9} {'output MB':>9} "
          f"{'B/sample':>8}")
    for r in rows:
        print(f"{r['km']:5g} {r['peak_mb']:8.0f} {r['wall']:7.1f} {r['run_wall']:7.1f} "
              f"{r['solver']:8.1f} {r['bare']:7.1f} {r['run_wall'] / r['bare']:8.2f} "
              f"{r['wall'] / r['bare']:9.2f} {r['output_mb']:9.1f} "
              f"{r['h5_per_sample']:8.0f}")


if __name__ == "__main__":
    main()
