"""Each post its own envelope: a rig file's `envelope` for every post and `envelope.posts.<label>`
overriding it (the issue's 7-post rig: wheel posts and aero actuators with other limits). Here
a 12-post test rig whose front posts (L1, R1) are smaller: stroke 0.10 m, speed 0.5 m/s,
acceleration 10 m/s^2; the others keep 0.150 m, 1.0 m/s, 30 m/s^2. The layout carries the
arrays, and the shaper, the envelope check, the excitations' check, the console and the
hydraulic posts each apply the post's own."""
import numpy as np
import pytest
import yaml

from nposts_sim.errors import InputError
from nposts_sim.paths import config_dir
from nposts_sim.rig.envelope import CommandShaper, Envelope
from nposts_sim.rig.layout import rig_layout

SMALL = Envelope(0.10, 0.5, 10.0)       # posts L1, R1
LARGE = Envelope(0.150, 1.0, 30.0)      # the others (config/rig.yaml)
FRONT = (0, 6)                          # L1, R1 in post order
DT = 1.0 / 205.0


def _rig(tmp_path, posts):
    d = yaml.safe_load((config_dir() / "rig.yaml").read_text())
    d["envelope"]["posts"] = posts
    p = tmp_path / "rig_two_envelopes.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


@pytest.fixture
def two_envelopes(tmp_path):
    small = dict(zip(("stroke_m", "speed_mps", "accel_mps2"), SMALL))
    yield rig_layout(_rig(tmp_path, {"L1": small, "R1": small}))
    rig_layout.cache_clear()


def _want(lay):
    return [SMALL if j in FRONT else LARGE for j in range(lay.n_posts)]


def test_the_layout_holds_one_envelope_per_post(two_envelopes):
    lay = two_envelopes
    for j, want in enumerate(_want(lay)):
        assert lay.envelope.post(j) == want
    assert not lay.envelope.uniform
    assert lay.envelope.describe() == "stroke 0.1..0.15 m, speed 0.5..1 m/s, accel 10..30 m/s^2"
    assert not lay.envelope.stroke_m.flags.writeable        # parameters: read-only


def test_a_partial_override_keeps_the_other_limits(tmp_path):
    lay = rig_layout(_rig(tmp_path, {"R6": {"speed_mps": 0.25}}))
    assert lay.envelope.post(11) == Envelope(0.150, 0.25, 30.0)
    assert lay.envelope.post(10) == LARGE


def test_the_shaper_limits_each_post_by_its_own_envelope(two_envelopes):
    # a step to 0.12 m on every post: the front posts stop at their 0.10 m stroke within their
    # 0.5 m/s and 10 m/s^2; the others reach 0.12 m faster than the front's limits allow
    lay = two_envelopes
    sh = CommandShaper(lay.envelope, DT)
    assert sh.n == lay.n_posts
    z, zd, zdd = sh.shape(np.full((400, lay.n_posts), 0.12))
    # per post the same numbers as a one-post shaper with that post's limits (bit-identical)
    for j, env in enumerate(_want(lay)):
        zj, zdj, zddj = CommandShaper(env, DT, 1).shape(np.full((400, 1), 0.12))
        assert np.array_equal(z[:, j], zj[:, 0]) and np.array_equal(zdd[:, j], zddj[:, 0])
    rest = [j for j in range(lay.n_posts) if j not in FRONT]
    assert np.all(z[-1, list(FRONT)] == 0.10) and np.all(z[-1, rest] == 0.12)
    # limits to rounding (a = dv/dt of O(1) m/s over 5 ms: 1e-9 m/s^2)
    assert np.abs(zd[:, list(FRONT)]).max() <= 0.5 + 1e-12
    assert np.abs(zdd[:, list(FRONT)]).max() <= 10.0 + 1e-9
    assert np.abs(zd[:, rest]).max() > 0.5 and np.abs(zdd[:, rest]).max() > 10.0


def test_the_envelope_check_uses_each_posts_limit(two_envelopes):
    lay = two_envelopes
    t = np.arange(0, 2.0, DT)
    w = 2 * np.pi * 0.5
    amp = 0.12                       # beyond the front posts' stroke only; speed 0.38 m/s
    z = np.outer(amp * np.sin(w * t), np.ones(lay.n_posts))
    zd = np.outer(amp * w * np.cos(w * t), np.ones(lay.n_posts))
    zdd = -w * w * z
    rep = lay.envelope.check(z, zd, zdd, t=t, names=lay.post_order)
    assert {(v.post, v.quantity, v.limit) for v in rep.violations} == {("L1", "stroke", 0.10),
                                                                       ("R1", "stroke", 0.10)}
    assert "post L1: stroke +0.12 m" in rep.summary()


def test_a_generated_run_is_refused_by_the_front_posts_limit(two_envelopes):
    from nposts_sim.rig.excitations import named_run
    with pytest.raises(InputError, match=r"post L1: stroke .* limit 0.1 m") as e:
        named_run("roll_120mm_0.5hz", two_envelopes)
    assert "stroke 0.1..0.15 m" in str(e.value)


def test_the_console_clamps_each_post_to_its_own_stroke(two_envelopes):
    from test_console import A, Clock, FakeSession      # the console's stand-in session
    from nposts_sim.rig.console import ConsoleConfig, RigConsole
    s = FakeSession()
    s.envelope = two_envelopes.envelope
    clock = Clock()
    c = RigConsole(s, ConsoleConfig(mode="fast"), clock=clock)
    c.command_posts(A, "t", np.full(12, 0.12), clock.now)
    assert c.clamped == 1
    want = np.where(np.isin(np.arange(12), FRONT), 0.10, 0.12)
    assert np.array_equal(c.setpoint.at(s.t + 1.0 / 205.0), want)
    c = RigConsole(s, ConsoleConfig(mode="fast", envelope_policy="reject"), clock=clock)
    c.command_posts(A, "t", np.full(12, 0.12), clock.now)
    assert c.rejected["envelope"] == 1
    assert "envelope stroke 0.1..0.15 m" in f"envelope {c.envelope.describe()}"


def test_hydraulic_posts_keep_their_margins_beyond_a_posts_stroke(two_envelopes):
    from nposts_sim.rig.vehicle import hydraulic_actuators
    from nposts_sim.scene.hydraulics import defaults
    d = defaults()
    acts = hydraulic_actuators(two_envelopes)
    assert [a["body"] for a in acts] == list(two_envelopes.post_joints)
    shift = 0.10 - d["sized_for_stroke_m"]
    for j, a in enumerate(acts):
        if j in FRONT:
            assert a["actuator"]["half_stroke_m"] == pytest.approx(d["actuator"]["half_stroke_m"] + shift)
            assert a["actuator"]["cushion_start_m"] == pytest.approx(d["actuator"]["cushion_start_m"] + shift)
            assert a["interlocks"]["displacement_limit_m"] == pytest.approx(
                d["interlocks"]["displacement_limit_m"] + shift)
        else:
            assert a == {"body": two_envelopes.post_joints[j]}      # the file's own values
    # the reference rig's posts are the size the file is for: no overrides
    assert all(len(a) == 1 for a in hydraulic_actuators(rig_layout()))


def test_a_hydraulic_scene_on_the_rig_builds_each_actuator(two_envelopes):
    from nposts_sim.scene import load_scene
    spec = load_scene({"rig": {"layout": two_envelopes.source, "posts": "hydraulic"}})
    half = [a["half_stroke_m"] for a in spec["hydraulics"]["actuators"]]
    assert half[0] == half[6] == pytest.approx(0.115) and half[1] == 0.165


@pytest.mark.parametrize("posts, key", [
    ({"L9": {"stroke_m": 0.1}}, r"envelope\.posts\.L9: no such post"),
    ({"L1": {"stroke_mm": 100}}, r"envelope\.posts\.L1\.stroke_mm: unknown key"),
    ({"L1": {"accel_mps2": -1}}, r"envelope\.posts\.L1\.accel_mps2: must be positive"),
    ({"L1": 0.1}, r"envelope\.posts\.L1: expected a mapping"),
])
def test_a_bad_post_envelope_names_the_key(tmp_path, posts, key):
    with pytest.raises(InputError, match=key) as e:
        rig_layout(_rig(tmp_path, posts))
    assert "\n" not in str(e.value)
