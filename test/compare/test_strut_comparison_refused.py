"""The comparison's metrics are road-arm angles (deg): a strut vehicle (rig_car: its stations'
coordinate is a travel in m) is refused with one line naming the strut stations, before a bag
is read or anything simulated, instead of reporting metres as degrees."""
import numpy as np
import pytest

from nposts_sim.compare.metrics import RunningStats, compute_report
from nposts_sim.errors import InputError
from nposts_sim.rig.files import layout_of_scene


@pytest.fixture(scope="module")
def car():
    lay = layout_of_scene("rig_car")
    assert lay.is_strut.all()
    return lay


def test_the_metrics_refuse_a_strut_layout(car):
    t = np.arange(100) / car.sample_rate_hz
    q = np.zeros((100, car.n_posts))
    with pytest.raises(InputError, match=r"road-arm angles only: stations L1, L2, R1, R2 .* struts") as e:
        compute_report(t, q, q, layout=car)
    assert "\n" not in str(e.value)
    with pytest.raises(InputError, match="struts"):
        RunningStats(layout=car)


def test_replay_on_a_strut_scene_is_refused_before_reading_the_bag(tmp_path):
    from nposts_sim.replay_cli import replay
    with pytest.raises(InputError, match="struts"):
        replay(tmp_path / "no_such_bag", scene="rig_car")
