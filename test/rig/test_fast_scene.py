"""rig_fast: the default vehicle with 216 contact points per wheel and the bare stable step."""
import numpy as np

from nposts_sim.scene import load_scene
from nposts_sim.simulator import Simulator


def test_rig_fast_is_the_default_with_216_points_and_safety_one():
    fast = Simulator(load_scene("rig_fast"))
    default = Simulator(load_scene("rig_default"))
    assert len(fast.cm.pts) == 12 * 72 * 3 and len(default.cm.pts) == 12 * 144 * 4
    # same limiting element (the arm's axle pins), so the limit is the estimate x 1.0 / 0.8;
    # the step is the largest one below it with a whole number of steps per 205 Hz sample
    assert fast.built.dt_element == default.built.dt_element
    np.testing.assert_allclose(fast.built.dt_limit / default.built.dt_limit, 1.0 / 0.8, rtol=1e-12)
    for sim in (fast, default):
        n = round(1.0 / (205.0 * sim.dt))
        assert sim.dt <= sim.built.dt_limit and 1.0 / (205.0 * (n - 1)) > sim.built.dt_limit
        np.testing.assert_allclose(n * sim.dt, 1.0 / 205.0, rtol=1e-12)
    np.testing.assert_array_equal(fast.model.mass, default.model.mass)
