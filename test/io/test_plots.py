"""Plots produce non-empty PNG files."""
import numpy as np
import pytest

from nposts_sim.errors import InputError
from nposts_sim.io.plots import plot_compare, plot_run
from nposts_sim.rig.excitations import post_motion, run_by_name, sample_times
from nposts_sim.rig.layout import rig_layout

LAY = rig_layout()

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _data():
    spec = run_by_name("shake_70mm_1.0hz")
    t = sample_times(spec)
    z, _, _ = post_motion(spec, t)
    theta = np.radians(30.0) - z / 0.405
    return t, z, theta


def test_plot_run_writes_png(tmp_path):
    t, z, th = _data()
    p = plot_run(tmp_path / "out" / "run.png", t, z, th, "harmonic shake 1.0 Hz 70 mm", layout=LAY)
    data = p.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 20_000   # a 1200x1500 figure with 13 panels


def test_plot_compare_writes_png(tmp_path):
    t, _, th = _data()
    p = plot_compare(tmp_path / "cmp.png", t, th, th * 1.05, "shake 1.0 Hz 70 mm: experiment vs simulation",
                     layout=LAY)
    data = p.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 20_000


def test_plot_rejects_wrong_shapes(tmp_path):
    t, z, th = _data()
    with pytest.raises(InputError, match="theta_rad must have shape"):
        plot_run(tmp_path / "x.png", t, z, th[:, :6], "x", layout=LAY)


def test_plot_compare_draws_a_strut_layout(tmp_path):
    # a strut vehicle's travel (m; drawn in mm through layout.display) and the layout's shapes
    lay = LAY.with_suspension(["strut"] * LAY.stations_per_side)
    t, _, th = _data()
    fig_png = plot_compare(tmp_path / "s.png", t, th * 0.1, th * 0.1, "strut", layout=lay)
    assert fig_png.read_bytes()[:8] == PNG_MAGIC
    with pytest.raises(InputError, match="measured must have shape"):
        plot_compare(tmp_path / "x.png", t, th[:, :6], th, "x", layout=lay)
