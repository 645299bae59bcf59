"""The main job end to end against its own simulation: railride run ride_quality.

Run: python benchmarks/bench_main_job.py [--repeat 3]

Each repeat runs ``railride run ride_quality`` in a fresh interpreter and
times the whole command; the run's ``metrics.json`` holds the wall time of
its simulation alone (``wall_time``: the Exudyn solve and the response read
out). Prints the medians and their ratio (the issue's target: 1.5), and the
phases of one run in this process (imports, simulation, rating, the
frequency-domain estimate, the files, the figures) to show where the rest
goes.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def command(folder: Path, k: int) -> tuple[float, float]:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "railride", "run", "ride_quality",
                    "--results", str(folder), "--run", f"r{k}", "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    metrics = json.loads((folder / "ride_quality" / f"r{k}" / "metrics.json")
                         .read_text())
    return wall, metrics["wall_time"]


def phases(folder: Path) -> list[tuple[str, float]]:
    marks = [("start", time.perf_counter())]

    def mark(name):
        marks.append((name, time.perf_counter()))

    import railride
    from railride.scenarios.run import ride
    from railride.scenarios.run.points import grid, run_point
    from railride.scenarios.run.validation import validate

    scenario = railride.load_scenario(ride.__file__.replace(
        "run/ride.py", "ride_quality.toml"))
    mark("import railride, load")
    validate(scenario)
    import exudyn  # noqa: F401
    import scipy.signal  # noqa: F401
    mark("validate, import exudyn, scipy.signal")
    point = grid(scenario)[0]
    run = run_point(scenario.values, point, scenario.base_dir)
    mark("simulate and rate")
    run = ride._with_spectrum(scenario, run, point)
    mark("frequency-domain estimate")
    from railride.scenarios.output.figures import ride_figures
    from railride.scenarios.output.tables import write_psd, write_timeseries
    mark("import matplotlib")
    write_timeseries(folder / "timeseries.csv", run.response)
    write_psd(folder / "psd.csv", run.response, run.run_in)
    mark("timeseries.csv, psd.csv")
    ride_figures(folder, run)
    mark("five figures")
    return [(b, y - x) for (_, x), (b, y) in zip(marks, marks[1:], strict=False)]


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        runs = [command(Path(tmp), k) for k in range(args.repeat)]
        wall = statistics.median(r[0] for r in runs)
        simulation = statistics.median(r[1] for r in runs)
        print(f"railride run ride_quality: {wall:.2f} s, its simulation "
              f"{simulation:.2f} s, ratio {wall / simulation:.2f} (medians of "
              f"{args.repeat})")
        print("phases of one run in this process [s]:")
        for name, seconds in phases(Path(tmp)):
            print(f"  {name:<40} {seconds:6.2f}")


if __name__ == "__main__":
    main()
