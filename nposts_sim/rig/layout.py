"""The rig's layout: every fact of the N-post rig that code needs, loaded once from config/rig.yaml.

``rig_layout()`` -> :class:`RigLayout` (cached per file and its contents). Nothing else in the
package spells a post count, a post name or a sample rate: post order, joint names, array
sizes, CSV columns, bag joint names, the comparator's arm labels, the envelope and the pans'
positions all come from here.

Posts and wheel stations. A vehicle has two sides, left (``L``) and right (``R``), each with
``stations_per_side`` wheel stations numbered 1 (front) .. n (rear); a post stands under each
wheel. Post order (index 0 .. n_posts - 1): side-major, left first, front to rear on each side
(``L1 .. Ln R1 .. Rn``), the order of every per-post array. Joint and body names follow the
labels: ``post_L1``, ``road_arm_L1``, ``wheel_L1``, ``pan_L1``.

Suspension. Each station is a trailing arm (joint ``road_arm_L1``: its coordinate the arm
angle, rad) or a strut (joint ``strut_L1``, prismatic: its coordinate the strut travel, m;
rig/strut.py). The rig file alone says trailing arms when it gives the arm pivots, struts
when it gives the wheel centres; the vehicle file's ``suspension`` list decides for a scene
(rig/files.py scene_layout).

Validated with the scene readers (nposts_sim.scene.checks): a bad value is an InputError of one
line naming the file and the key (``.../rig.yaml: envelope.accel_mps2: must be positive``).
Units SI, angles rad (REP-103; hull frame, origin at the hull CG).
"""
from __future__ import annotations

import functools
import math
from pathlib import Path
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from nposts_sim.paths import config_file, load_yaml

from .envelope import Envelope

STRUT_JOINT = "strut_"              # a strut station's prismatic joint (rig/strut.py)
SIDES = ("L", "R")                  # side labels, left first (hull frame y > 0 is left)
SIDE_KEYS = ("left", "right")       # their keys in the YAML files
PAN_KINDS = ("stops", "flat")
PAN_KEYS = (("size_x", "size_x_m"), ("size_y", "size_y_m"), ("stop_radius", "stop_radius_m"),
            ("stop_offset_x", "stop_offset_x_m"), ("rail_height", "rail_height_m"),
            ("rail_offset_y", "rail_offset_y_m"))   # core.contact.PanGeometry field, YAML key


def _frozen(a, dtype=float):
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


class RigLayout(NamedTuple):
    """The rig as data (parameters only, no state). Per-post arrays are (n_posts,), post order."""
    source: str                 # the rig file it was read from
    stations_per_side: int      # wheel stations (and posts) on each side
    post_order: tuple           # ("L1", .., "Ln", "R1", .., "Rn")
    sample_rate_hz: float       # the lab's sampling of every channel (and the node's rate)
    side: np.ndarray            # (n_posts,) int 0 = left, 1 = right
    station: np.ndarray         # (n_posts,) int 0 = front station .. stations_per_side - 1
    pivot_x: np.ndarray         # (n_posts,) m, arm pivot, hull frame (a rig file giving the
                                #   wheel centres, stations.wheel_*_m: the wheel centre)
    pivot_y: np.ndarray         # (n_posts,) m
    pivot_z: float              # m
    arm_length_m: float         # pivot to axle (0: the rig file gives the wheel centres)
    rest_angle_rad: float       # design arm angle below the hull's horizontal plane
    wheel_radius_m: float
    pan_x: np.ndarray           # (n_posts,) m, pan centre x (under the wheel's static contact point)
    pan_y: np.ndarray           # (n_posts,) m, pan centre y
    pan_z: float                # m, the wheels' static contact point (plate top, undeflected)
    pan_kind: tuple             # (n_posts,) 'stops' | 'flat'
    pan: MappingProxyType       # core.contact.PanGeometry fields (m): every post's dishpan
    envelope: Envelope          # post limits, (n_posts,) arrays: the rig file's `envelope` for
                                #   every post, `envelope.posts.<label>` overriding a post's
    suspension: tuple = ()      # (n_posts,) "trailing_arm" | "strut" (() : trailing arms)

    @property
    def n_posts(self) -> int:
        return len(self.post_order)

    def names(self, prefix: str) -> tuple:
        """Per-post names ``prefix + label``: names("post_") -> ("post_L1", ...)."""
        return tuple(prefix + p for p in self.post_order)

    @property
    def post_joints(self) -> tuple:
        """Joint names of the posts: post_L1 .. post_Rn."""
        return self.names("post_")

    @property
    def is_strut(self) -> np.ndarray:
        """(n_posts,) bool: the station is a strut (its coordinate in m, not rad)."""
        return np.array([k == "strut" for k in self.suspension] or [False] * self.n_posts)

    @property
    def arm_joints(self) -> tuple:
        """Each station's suspension joint: road_arm_L1 (a trailing arm; also its body's name)
        or strut_L1 (a strut's prismatic joint), post order."""
        return tuple((STRUT_JOINT if s else "road_arm_") + p
                     for p, s in zip(self.post_order, self.is_strut))

    def with_suspension(self, kinds) -> "RigLayout":
        """This layout with each station's suspension from ``kinds`` (one per station, front
        to rear: "trailing_arm" | "strut"), both sides alike."""
        return self._replace(suspension=tuple(kinds[k] for k in self.station))

    def display(self, q):
        """Suspension coordinates q (..., n_posts) in SI -> (values, units): arm angles in deg,
        strut travel in mm; units (n_posts,) "deg" | "mm"."""
        q = np.asarray(q, dtype=float)
        strut = self.is_strut
        if not strut.any():
            return np.degrees(q), ("deg",) * self.n_posts
        return (np.where(strut, 1e3 * q, np.degrees(q)),
                tuple("mm" if s else "deg" for s in strut))

    def side_posts(self, side: int) -> np.ndarray:
        """Post indices of one side (0 left, 1 right), front to rear."""
        return np.nonzero(self.side == side)[0]

    def span(self, side=None) -> str:
        """'L1..L6' (side 0), 'R1..R6' (side 1) or 'L1..R6' (every post): for messages."""
        names = self.post_order if side is None else [self.post_order[i] for i in self.side_posts(side)]
        return f"{names[0]}..{names[-1]}"

    @property
    def pairs(self) -> tuple:
        """(left index, right index) of each station, front to rear."""
        return tuple(zip(self.side_posts(0).tolist(), self.side_posts(1).tolist()))


def _read(path: str) -> RigLayout:
    from nposts_sim.scene.checks import Reader

    d = load_yaml(path)
    r = Reader(d, "", path)
    st = r.mapping("stations")
    # either trailing-arm pivots (pivot_x_m ...: the wheels follow from the arm geometry) or
    # the wheel centres themselves (wheel_x_m ...: strut vehicles; no arm)
    given = "wheel" if st.has("wheel_x_m") else "pivot"
    pivot_x = st.array(f"{given}_x_m", min_len=1)      # one per station, front to rear
    n = len(pivot_x)
    py = st.mapping(f"{given}_y_m")
    pivot_y = [py.number(k) for k in SIDE_KEYS]
    py.done()
    pivot_z = st.number(f"{given}_z_m")
    st.done()
    order = r.raw("post_order")
    want = [s + str(k + 1) for s in SIDES for k in range(n)]
    if order != want:
        r.fail("post_order", f"must be {want} (side-major, left first, stations front to rear as "
                             f"in stations.pivot_x_m), got {order!r}")
    rate = r.number("sample_rate_hz", positive=True)
    if given == "pivot":
        arm = r.mapping("arm")
        length = arm.number("length_m", positive=True)
        rest = arm.number("rest_angle_rad")
        arm.done()
    else:                    # the "pivot" is the wheel centre: an arm of length 0
        length, rest = 0.0, 0.0
    wheel = r.mapping("wheel")
    radius = wheel.number("radius_m", positive=True)
    wheel.done()
    pans = r.mapping("pans")
    kinds = _pan_kinds(pans, n)
    pan = MappingProxyType({f: pans.number(k, positive=True) for f, k in PAN_KEYS})
    pans.done()
    envelope = _envelope(r.mapping("envelope"), want)
    r.done()
    # data sheet "Posts and dishpans": each pan centred under its wheel's static contact
    # point: the trailing arm at rest puts the axle L cos(rest) behind and L sin(rest) below
    # the pivot, in the pivot's y plane; the contact point is a wheel radius below the axle
    pan_x = [x - length * math.cos(rest) for x in pivot_x.tolist()]
    pan_z = pivot_z - length * math.sin(rest) - radius
    if n > 1 and not pan_x[0] > pan_x[-1]:
        r.fail(f"stations.{given}_x_m", f"station 1 (front) must have a larger x than station {n}")
    return RigLayout(
        source=str(path), stations_per_side=n, post_order=tuple(want), sample_rate_hz=rate,
        side=_frozen([s for s in range(2) for _ in range(n)], np.int64),
        station=_frozen(list(range(n)) * 2, np.int64),
        pivot_x=_frozen(pivot_x.tolist() * 2), pivot_y=_frozen([pivot_y[0]] * n + [pivot_y[1]] * n),
        pivot_z=pivot_z, arm_length_m=length, rest_angle_rad=rest, wheel_radius_m=radius,
        pan_x=_frozen(pan_x * 2), pan_y=_frozen([pivot_y[0]] * n + [pivot_y[1]] * n), pan_z=pan_z,
        pan_kind=kinds, pan=pan, envelope=envelope,
        suspension=("strut" if given == "wheel" else "trailing_arm",) * (2 * n))


def _pan_kinds(pans, n) -> tuple:
    """`pans.kinds`: one per station, both sides alike ([stops, flat, ..]), or per side
    ({left: [..], right: [..]}) -> (n_posts,) post order."""
    kinds = pans.raw("kinds")
    sides = [kinds.get(k) for k in SIDE_KEYS] if isinstance(kinds, dict) else [kinds, kinds]
    extra = sorted(set(kinds) - set(SIDE_KEYS), key=str) if isinstance(kinds, dict) else []
    for key, ks in zip(SIDE_KEYS, sides):
        where = f"kinds.{key}" if isinstance(kinds, dict) else "kinds"
        if extra:
            pans.fail(f"kinds.{extra[0]}", "unknown key (known here: left, right)")
        if not isinstance(ks, list) or len(ks) != n or any(k not in PAN_KINDS for k in ks):
            pans.fail(where, f"expected {n} entries (one per station) each 'stops' or 'flat', "
                             f"got {ks!r}")
    return tuple(sides[0]) + tuple(sides[1])


ENVELOPE_KEYS = ("stroke_m", "speed_mps", "accel_mps2")     # Envelope's fields, in order


def _envelope(env, labels) -> Envelope:
    """The ``envelope`` section: limits for every post, optionally ``posts: {L1: {stroke_m:
    ...}, ...}`` overriding any of them for the posts named -> Envelope of (n_posts,) arrays."""
    base = [env.number(k, positive=True) for k in ENVELOPE_KEYS]
    per = np.array([base] * len(labels)).T              # (3, n_posts)
    posts = env.mapping("posts", {})
    for label in list(posts.data):
        if label not in labels:
            posts.fail(label, f"no such post (posts: {', '.join(labels)})")
        one = posts.mapping(label)
        for q, k in enumerate(ENVELOPE_KEYS):
            per[q, labels.index(label)] = one.number(k, base[q], positive=True)
        one.done()
    posts.done()
    env.done()
    return Envelope(*(_frozen(a) for a in per))


@functools.lru_cache(maxsize=8)
def _cached(path: str, stamp: tuple) -> RigLayout:
    return _read(path)


def rig_layout(path=None) -> RigLayout:
    """The layout of ``config/rig.yaml`` (or ``path``), read once per file and contents
    (a rewritten file is read again: the cache key holds its size and modification time)."""
    p = (Path(path) if path is not None else config_file("rig.yaml")).resolve()
    try:
        s = p.stat()
        stamp = (s.st_size, s.st_mtime_ns)
    except OSError:
        stamp = ()                   # load_yaml names the missing file
    return _cached(str(p), stamp)


rig_layout.cache_clear = _cached.cache_clear
