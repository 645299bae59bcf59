"""
A small homologation sweep
==========================

The shipped ``homologation_sweep`` scenario runs 7 speeds x 3 secondary
suspensions x 3 track realisations x 2 track levels. This example writes a
small sweep scenario (2 speeds x 2 variants x 1 seed over 1 km) to a
temporary folder, checks it and runs it as ``railride run FILE`` would:
every grid point is written to its own file as soon as it is known, one
table (``metrics.csv``) is rebuilt from them, and the carbody statistics
are held against the limits for a verdict.
"""

# %%
# The scenario file
# -----------------
#
# Every key of every section is listed in the :ref:`scenario file reference
# <scenario-reference>`; values take units.

import shutil
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import railride

SCENARIO = """\
[scenario]
name = "small_sweep"
kind = "sweep"
description = "Reference coach, two speeds, nonlinear and linear secondary."

[secondary]
variants = ["nonlinear", "linear"]

[track]
spectra = ["ore-b176-low"]
seeds = [1]

[run]
speeds = ["120 km/h", "160 km/h"]
distance = "1 km"
time_step = "4 ms"      # 0.5 % in the acceleration rms (convergence test)
output_step = "4 ms"
run_in = "5 s"

[limits]
rms = "0.75 m/s^2"
max = "2.5 m/s^2"

[sweep]
workers = 1
"""

workdir = Path(tempfile.mkdtemp(prefix="railride-sweep-"))
path = workdir / "small_sweep.toml"
path.write_text(SCENARIO, encoding="utf-8")

scenario = railride.load_scenario(path)
print(scenario.kind, scenario.name)
print("speeds [m/s]:", scenario.values["run"]["speeds"])

# %%
# Run it
# ------
#
# :meth:`Scenario.run <railride.Scenario.run>` with a results folder writes
# ``<results>/small_sweep/sweep-<hash>/``; the hash of the sweep's identity
# (the values that change results and the SHA-256 of every file it reads;
# not the description nor the worker count) names the folder, so the same
# call again finds every point done and computes nothing, and a changed
# input file makes a new folder. (:func:`railride.run_sweep` does the same
# with a choice of worker processes or a Dask scheduler.)

summary = scenario.run(results=workdir / "results")
print(f"{summary.total} points, {summary.computed} computed, "
      f"{summary.failed} failed, verdict {'PASS' if summary.passed else 'FAIL'}, "
      f"{summary.wall_time:.1f} s")
print("folder:", summary.folder.relative_to(workdir))
print(sorted(p.name for p in summary.folder.iterdir()))

# %%
again = railride.run_sweep(scenario, results=workdir / "results", progress=False)
print(f"run again: {again.computed} computed, {again.skipped} already done")

# %%
# The table
# ---------
#
# :meth:`SweepSummary.to_pandas <railride.SweepSummary.to_pandas>` is
# ``metrics.csv``: one row per grid point, every metric in SI.

table = summary.to_pandas()
table[["speed_kmh", "variant", "status", "rms_centre", "n_mvz_front", "wz_centre",
       "rms_filtered_front", "max_filtered_front", "all_pass"]].round(3)

# %%
# Against speed
# -------------

fig, (ax_rms, ax_nmv) = plt.subplots(1, 2, figsize=(10, 3.8))
for variant, rows in table.groupby("variant"):
    rows = rows.sort_values("speed_kmh")
    ax_rms.plot(rows["speed_kmh"], rows["max_filtered_front"], "o-", label=variant)
    ax_nmv.plot(rows["speed_kmh"], rows["n_mvz_front"], "o-", label=variant)
ax_rms.axhline(scenario.values["limits"]["max"], color="0.4", ls="--",
               label="limit")
ax_rms.set_ylabel("0.4-10 Hz maximum, front [m/s²]")
ax_nmv.set_ylabel("N_MVZ, front [-]")
for ax in (ax_rms, ax_nmv):
    ax.set_xlabel("speed [km/h]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
fig.tight_layout()

# %%
# The temporary folder goes when the example ends.

shutil.rmtree(workdir)
