import textwrap

import pytest

SMALL = """
[scenario]
name = "{name}"
kind = "{kind}"
description = "test scenario"

[secondary]
variants = {variants}

[track]
spectra = ["ore-b176-low"]
seeds = {seeds}

[run]
speeds = {speeds}
distance = "{distance}"
time_step = "4 ms"
output_step = "4 ms"
run_in = "3 s"
"""


@pytest.fixture
def small_scenario(tmp_path):
    def make(kind="ride", variants='["nonlinear"]', seeds="[1]",
             speeds='["160 km/h"]', distance="500 m", name="t", extra=""):
        path = tmp_path / f"{name}.toml"
        path.write_text(textwrap.dedent(SMALL.format(
            name=name, kind=kind, variants=variants, seeds=seeds, speeds=speeds,
            distance=distance)) + extra)
        return path
    return make
