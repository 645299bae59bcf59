"""The figure helpers that are not the run folder's figures themselves."""

import io
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from railride.vehicle.plots import draw_hysteresis, hold_empty_log


def test_a_zero_response_draws_on_a_log_axis_without_a_warning():
    # a level rail's PSDs are zeros: matplotlib warned "Data has no positive
    # values" at every autoscale, an error under the suite's filter
    fig = Figure()
    FigureCanvasAgg(fig)
    ax, other = fig.subplots(1, 2)
    ax.semilogy([0.0, 1.0, 2.0], [0.0, 0.0, 0.0])
    hold_empty_log(ax, 7)
    ax.set_xlim(0, 2)
    assert ax.get_ylim() == pytest.approx((1e-7, 1.0))
    other.semilogy([0.0, 1.0, 2.0], [0.0, 1e-3, 1e-2])
    hold_empty_log(other, 7)  # positive data: left to autoscale
    assert other.get_autoscaley_on()
    fig.savefig(io.BytesIO(), format="png")


def test_identical_element_loops_are_drawn_once_and_named_together():
    """The two elements of a bogie move alike in the vertical model: drawn
    apart, the legend named four loops and the figure showed two."""
    z = np.linspace(0.0, 1e-2, 50)
    response = SimpleNamespace(
        time=np.arange(50.0), element_names=("front_1", "front_2", "rear_1", "rear_2"),
        element_compression=(z, z.copy(), 0.5 * z, 0.5 * z),
        element_force=(1e5 * z, 1e5 * z, 4e4 * z, 4e4 * z + 1.0))
    ax = Figure().subplots()
    draw_hysteresis(ax, response)
    assert [line.get_label() for line in ax.get_lines()] == [
        "front_1 = front_2", "rear_1", "rear_2"]
    np.testing.assert_array_equal(ax.get_lines()[0].get_ydata(), 1e5 * z / 1e3)  # kN
