"""The calibration's parameters: names, SI values, typical scales, bounds, and the scene they make.

A parameter is KIND:WHEEL (per wheel, WHEEL a post label of the rig layout, L1..R6) or a
global KIND:

| kind | scene key (rig:) | unit | scale | resolution |
|---|---|---|---|---|
| stiffness | wheels.stiffness_factor | - | 0.05 | 0.25 |
| damping | wheels.damping_factor | - | 0.1 | 0.5 |
| friction | wheels.friction_moment_Nm | N m | 0.2 x nominal | 0.5 x nominal |
| pan_x | wheels.pan_offset_m (wheel fore-aft in its dishpan) | m | 0.01 | 0.05 |
| contact_stiffness | contact_stiffness_scale (global) | - | 0.2 | 0.5 |

`scale` is the parameter's typical size of change: the optimiser's x_scale, and the finite-
difference step is STEP_FRACTION of it. `resolution` is the width the data must narrow a
parameter to for it to count as pinned down (calib/fit.py: its 95 % interval's half-width
must be below it): a quarter of the stiffness factor, half the damping curve's or the friction
moment's size, 5 cm of pan position (the pan's half-length to the stops is 0.45 m).
"""
from __future__ import annotations

import copy
import fnmatch
from pathlib import Path
from typing import NamedTuple

import numpy as np

from nposts_sim.errors import InputError
from nposts_sim.rig.layout import rig_layout

STEP_FRACTION = 0.2


class Kind(NamedTuple):
    key: str            # key in rig: (wheels.<k> per wheel, else top level)
    per_wheel: bool
    unit: str
    scale: float        # typical change (absolute, or x nominal when relative)
    resolution: float
    lo: float           # bounds (absolute, or x nominal when relative)
    hi: float
    relative: bool = False   # scale / resolution / bounds are fractions of the nominal value


KINDS = {
    "stiffness": Kind("stiffness_factor", True, "-", 0.05, 0.25, 0.3, 3.0),
    "damping": Kind("damping_factor", True, "-", 0.1, 0.5, 0.05, 20.0),
    "friction": Kind("friction_moment_Nm", True, "N m", 0.2, 0.5, 0.01, 10.0, relative=True),
    "pan_x": Kind("pan_offset_m", True, "m", 0.01, 0.05, -0.15, 0.15),
    "contact_stiffness": Kind("contact_stiffness_scale", False, "-", 0.2, 0.5, 0.1, 10.0),
}


def parse_names(text: str, layout=None) -> list[str]:
    """'stiffness,damping:L*,contact_stiffness' -> ['stiffness:L1', ..., 'contact_stiffness'];
    wheels of ``layout`` (a RigLayout, default the default rig's)."""
    out = []
    for item in [s.strip() for s in str(text).split(",") if s.strip()]:
        kind, _, pat = item.partition(":")
        if kind not in KINDS:
            raise InputError(f"--params: unknown parameter kind {kind!r} in {item!r} (known: "
                             f"{', '.join(KINDS)})")
        if not KINDS[kind].per_wheel:
            if pat:
                raise InputError(f"--params: {kind} is global (no :WHEEL), got {item!r}")
            names = [kind]
        else:
            lay = rig_layout() if layout is None else layout
            wheels = [w for w in lay.post_order if fnmatch.fnmatch(w, pat or "*")]
            if not wheels:
                raise InputError(f"--params: {item!r} matches no wheel ({lay.span(0)}, {lay.span(1)})")
            names = [f"{kind}:{w}" for w in wheels]
        out += [n for n in names if n not in out]
    if not out:
        raise InputError("--params: no parameter given (e.g. stiffness,damping:L1)")
    return out


def scene_path(scene) -> Path | None:
    """The file of a scene given by name (config/scenes) or path; None for a dict."""
    from nposts_sim.paths import config_dir
    if isinstance(scene, dict):
        return None
    p = Path(scene or "rig_default")
    if not p.exists() and not p.suffix:
        p = config_dir() / "scenes" / f"{p.name}.yaml"
    if not p.exists():
        raise InputError(f"scene {str(scene)!r}: no such file (nor a scene of that name in "
                         f"{config_dir() / 'scenes'})")
    return p


def raw_scene(scene) -> dict:
    """The scene's YAML as a dict (not expanded): a name in config/scenes, a path or a dict."""
    from nposts_sim.paths import load_yaml
    p = scene_path(scene)
    d = copy.deepcopy(scene) if p is None else load_yaml(p)
    if not isinstance(d.get("rig"), dict):
        raise InputError(f"scene {scene!r}: calibration needs a rig scene (a `rig:` section)")
    return d


class ParamSet:
    """The chosen parameters on a base scene: x (SI values) <-> scene dicts. The wheels and the
    nominal friction are those of the base scene's rig and vehicle files (`rig: {layout,
    vehicle}`, rig/files.py; relative to ``source``, the base scene's file, when it is given as
    a dict)."""

    def __init__(self, base_scene, names, source=None):
        from nposts_sim.rig.files import rig_files
        from nposts_sim.rig.vehicle import vehicle_data
        p = scene_path(base_scene)
        self.source = str(p) if p is not None else source
        self.base = raw_scene(base_scene)
        self.names = list(names)
        rig = self.base["rig"]
        wheels = rig.get("wheels") or {}
        files = rig_files(rig, self.source)
        self.layout = rig_layout(files.layout)
        fn = float(vehicle_data(files.vehicle)["friction"]["moment_Nm"])
        self.nominal_friction = fn
        self.wheels = self.layout.post_order
        off = [n for n in self.names if KINDS[n.partition(":")[0]].per_wheel
               and n.partition(":")[2] not in self.wheels]
        if off:
            raise InputError(f"--params: {off[0]}: no such wheel on the rig {self.layout.source} "
                             f"({self.layout.span(0)}, {self.layout.span(1)})")
        x0, scale, res, lo, hi = [], [], [], [], []
        for n in self.names:
            kind, _, w = n.partition(":")
            k = KINDS[kind]
            if k.per_wheel:
                default = fn if kind == "friction" else (0.0 if kind == "pan_x" else 1.0)
                v = float(np.asarray(wheels.get(k.key, [default] * len(self.wheels)), float)
                          [self.wheels.index(w)])
            else:
                v = float(rig.get(k.key, 1.0))
            ref = fn if k.relative else 1.0
            x0.append(v)
            scale.append(k.scale * ref)
            res.append(k.resolution * ref)
            lo.append(k.lo * ref)
            hi.append(k.hi * ref)
        self.x0, self.scale, self.resolution = map(np.array, (x0, scale, res))
        self.lo, self.hi = np.array(lo), np.array(hi)
        bad = [n for n, v, a, b in zip(self.names, self.x0, self.lo, self.hi) if not a <= v <= b]
        if bad:
            raise InputError(f"scene's start value of {bad[0]} lies outside its bounds")

    @property
    def param_arm(self):
        """Each parameter's wheel (post index), -1 for a global one (calib/jacobian.py)."""
        return np.array([self.wheels.index(n.partition(":")[2]) if n.partition(":")[2] else -1
                         for n in self.names])

    def base_scene(self):
        """The base scene as a dict its rig and vehicle files resolve from (the warm start's
        base: calib/evaluate.py)."""
        return self.scene(self.x0, name=self.base.get("name", "base"))

    def unit(self, name):
        return KINDS[name.partition(":")[0]].unit

    def scene(self, x, name="calibrated"):
        """The base scene's dict with the parameters set to x."""
        d = copy.deepcopy(self.base)
        d["name"] = name
        rig = d["rig"]
        wheels = dict(rig.get("wheels") or {})
        for n, v in zip(self.names, np.asarray(x, float)):
            kind, _, w = n.partition(":")
            k = KINDS[kind]
            if k.per_wheel:
                default = self.nominal_friction if kind == "friction" else \
                    (0.0 if kind == "pan_x" else 1.0)
                arr = [float(a) for a in wheels.get(k.key, [default] * len(self.wheels))]
                arr[self.wheels.index(w)] = float(v)
                wheels[k.key] = arr
            else:
                rig[k.key] = float(v)
        if wheels:
            rig["wheels"] = wheels
        return d
