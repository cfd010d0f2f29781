"""The Plant interface: ``play(drive (n, n_posts) m at fs) -> responses (n, n_out)``.

* :class:`RigPlant` - the virtual rig (any rig scene, by name or path): every play starts
  from the settled rig (``RigSession.reset()``) and advances it sample by sample with
  ``advance(drive[k])``; response row k is the sample at the end of drive sample k. Works
  unchanged with ideal posts (the setpoint is the post motion) and with servo-hydraulic
  posts (``rig_hydraulic``: the setpoint goes to the servo loop and ``sample().post_z`` is
  the actual, lagging post). Responses are deviations from the settled state, in SI
  (post displacement m, road-arm angle rad). Sample-by-sample costs the same as the
  chunked ``run_driven`` (measured on rig_bolted: 0.34 s vs 0.36 s for 10 s simulated).
* :class:`LinearPlant` - an analytic discrete-time linear MIMO plant (modal state space),
  with its exact FRF, for the unit tests.
"""
from __future__ import annotations

from typing import Protocol, Sequence

import numpy as np

from nposts_sim.errors import InputError
from nposts_sim.rig.layout import rig_layout


def _names(layout=None):
    """The channel names of ``layout`` (default the default rig's): {POSTS, POST_CHANNELS,
    ARM_CHANNELS, CHANNELS}."""
    lay = rig_layout() if layout is None else layout
    return {"POSTS": lay.post_order, "POST_CHANNELS": lay.post_joints,
            "ARM_CHANNELS": lay.arm_joints, "CHANNELS": lay.post_joints + lay.arm_joints}


def channel_unit(name: str) -> str:
    return "m" if name.startswith("post_") else "rad"


def parse_channels(spec: str | Sequence[str] | None, default: str = "arms",
                   layout=None) -> list[str]:
    """'arms' | 'posts' | comma list of post_L1.. / road_arm_L1.. (also 'all') of the posts of
    ``layout`` (default the default rig's)."""
    names = _names(layout)
    posts, arms, channels = names["POST_CHANNELS"], names["ARM_CHANNELS"], names["CHANNELS"]
    if spec is None:
        spec = default
    items = spec.split(",") if isinstance(spec, str) else list(spec)
    out = []
    for it in (s.strip() for s in items):
        if not it:
            continue
        if it == "arms":
            out += arms
        elif it == "posts":
            out += posts
        elif it == "all":
            out += channels
        elif it in channels:
            out.append(it)
        else:
            raise InputError(f"unknown channel {it!r}: use arms, posts, or names {posts[0]}..{posts[-1]}, "
                             f"{arms[0]}..{arms[-1]}")
    if not out:
        raise InputError("no channels given")
    dup = sorted({c for c in out if out.count(c) > 1})
    if dup:
        raise InputError(f"channel(s) given twice: {dup}")
    return out


class Plant(Protocol):
    fs: float
    n_in: int
    outputs: list
    layout: object                   # the rig (RigLayout) of the inputs, or None (the default rig)

    def play(self, drive: np.ndarray, progress=None) -> np.ndarray: ...


def post_labels(plant) -> tuple:
    """The plant's input (post) labels: its layout's post order (default the default rig's)."""
    lay = getattr(plant, "layout", None)
    return (rig_layout() if lay is None else lay).post_order


class RigPlant:
    """The virtual rig as a plant: drives = the post setpoints (m), outputs = channels;
    ``fs`` default: the rig's sample rate."""

    def __init__(self, scene=None, outputs=("arms",), session=None, fs: float | None = None):
        from nposts_sim.rig.session import RigSession
        self.session = session or RigSession(scene, sample_rate_hz=fs)
        self.layout = self.session.layout              # the scene's rig
        self.outputs = parse_channels(outputs, layout=self.layout)
        self.n_in = self.session.n_posts
        self.fs = 1.0 / self.session.sample_period
        self.scene = self.session.sim.spec.get("name")
        self.envelope = self.session.envelope
        self.session.reset()
        s0 = self.session.sample()
        posts, arms = self.session.post_names, self.session.arm_names
        self._idx = [(0, posts.index(c)) if c.startswith("post_") else
                     (1, arms.index(c)) for c in self.outputs]
        self.rest = self._pick(s0.post_z, s0.arm_angle)
        self.plays = 0

    def _pick(self, post_z, arm):
        src = (post_z, arm)
        return np.array([src[k][j] for k, j in self._idx])

    def play(self, drive, progress=None):
        """Responses (n, n_out) to drive (n, n_in) from the settled rig, minus the rest values.
        Raises core.SolverInstability if the vehicle leaves the rig."""
        d = np.asarray(drive, float)
        if d.ndim != 2 or d.shape[1] != self.n_in:
            raise InputError(f"drive must have shape (n, {self.n_in}), got {d.shape}")
        sess = self.session
        sess.reset()
        y = np.empty((d.shape[0], len(self.outputs)))
        pk = [j for k, j in self._idx if k == 0]
        ak = [j for k, j in self._idx if k == 1]
        is_post = np.array([k == 0 for k, _ in self._idx])
        bar = progress(d.shape[0]) if progress else None
        per_s = max(1, int(round(self.fs)))       # progress in simulated seconds
        try:
            for k in range(d.shape[0]):
                s = sess.advance(d[k])
                y[k, is_post] = s.post_z[pk]
                y[k, ~is_post] = s.arm_angle[ak]
                if bar is not None and k % per_s == per_s - 1:
                    bar.update(per_s)
        finally:
            if bar is not None:
                bar.close()
        self.plays += 1
        return y - self.rest[None, :]


class LinearPlant:
    """y = D u + sum over modes of a damped second-order response, discretised exactly
    (zero-order hold) at fs. ``modes``: list of (f_hz, zeta, B (n_in,), C (n_out,)) with
    each mode's unit static gain, i.e. mode state q'' + 2 zeta w q' + w^2 q = w^2 (B.u),
    y += C q. ``D`` (n_out, n_in). ``layout``: the rig whose posts the inputs stand for
    (default the default rig's); ``fs`` default: its sample rate."""

    def __init__(self, D, modes, fs: float | None = None, outputs=None, layout=None):
        from scipy.signal import cont2discrete
        self.layout = layout
        fs = (rig_layout() if layout is None else layout).sample_rate_hz if fs is None else fs
        D = np.atleast_2d(np.asarray(D, float))
        n_out, n_in = D.shape
        nm = len(modes)
        A = np.zeros((2 * nm, 2 * nm))
        B = np.zeros((2 * nm, n_in))
        C = np.zeros((n_out, 2 * nm))
        for m, (f_hz, zeta, b, c) in enumerate(modes):
            w = 2 * np.pi * f_hz
            A[2 * m, 2 * m + 1] = 1.0
            A[2 * m + 1, 2 * m] = -w * w
            A[2 * m + 1, 2 * m + 1] = -2 * zeta * w
            B[2 * m + 1] = w * w * np.asarray(b, float)
            C[:, 2 * m] = np.asarray(c, float)
        self.Ad, self.Bd, self.C, self.D, _ = cont2discrete((A, B, C, D), 1.0 / fs, method="zoh")
        self.fs, self.n_in = float(fs), n_in
        self.outputs = list(outputs) if outputs is not None else [f"y{i}" for i in range(n_out)]
        self.plays = 0

    def frf(self, f):
        """Exact FRF of the discrete system (nf, n_out, n_in) at f (Hz)."""
        z = np.exp(2j * np.pi * np.asarray(f) / self.fs)
        I = np.eye(self.Ad.shape[0])
        return np.stack([self.C @ np.linalg.solve(zk * I - self.Ad, self.Bd) + self.D for zk in z])

    def play(self, drive, progress=None):
        from scipy.signal import dlsim
        u = np.asarray(drive, float)
        _, y, _ = dlsim((self.Ad, self.Bd, self.C, self.D, 1.0 / self.fs), u)
        self.plays += 1
        return np.asarray(y).reshape(u.shape[0], -1)


def rig_like_plant(n_out: int | None = None, fs: float | None = None, seed: int = 1,
                   gain: float = 1.0, layout=None):
    """An analytic plant shaped like the rig's post -> arm paths (one input per post, default
    one output per post, the rig's sample rate): a direct part
    (identity plus 10 % random coupling) and four damped modes (1.5, 3, 7, 12 Hz; zeta 0.25,
    0.2, 0.2, 0.15) each coupling every input to every output through unit vectors with
    static gain 0.5. Condition number below about 10 on every line (an exact inverse exists).
    ``layout``: the rig (default the default rig's)."""
    lay = rig_layout() if layout is None else layout
    n_in = lay.n_posts
    n_out = n_in if n_out is None else n_out
    rng = np.random.default_rng(seed)
    D = gain * (np.eye(n_out, n_in) + 0.1 * rng.standard_normal((n_out, n_in)))

    def unit(n):
        v = rng.standard_normal(n)
        return v / np.linalg.norm(v)
    modes = [(fm, z, gain * 0.5 * unit(n_in), unit(n_out))
             for fm, z in ((1.5, 0.25), (3.0, 0.2), (7.0, 0.2), (12.0, 0.15))]
    return LinearPlant(D, modes, fs, layout=layout)
