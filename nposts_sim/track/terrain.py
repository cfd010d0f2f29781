"""Terrain: a rigid ground surface from a profile z(x) along the world x axis (docs/track.md).

`terrain_profile(reader)` reads a `terrain:` mapping and returns the polyline (x, z) (m) that
the contact section's `profile:` slave sweeps across the width into polygon strips
(core.contact.geometry.profile_strips). Profiles (`profile:` key):

* flat:     z = 0 on [start, start + length]
* bump:     a 1-cos bump of `height` and `length_x` (base length) starting at `at`
            z = height (1 - cos(2 pi (x - at) / length_x)) / 2, sampled every `spacing`
* step:     z = 0 before `at`, `height` after it (a vertical riser; height < 0: a step down)
* ditch:    z = -depth on [at, at + ditch_width] (vertical walls)
* iso8608:  the random road of rig/road_input.py (class a..h, `seed`), sampled every `spacing`

Every length is in m; the surface's friction is the contact's asperity model (pair rules).
"""
import numpy as np

from nposts_sim.rig.road_input import iso8608_profile

PROFILES = ("flat", "bump", "step", "ditch", "iso8608")
ROAD_CLASSES = tuple("abcdefgh")


def terrain_profile(r):
    """(x, z) arrays of the profile read from the Reader `r` (keys: module docstring, plus
    `start`, `length`, `spacing`); errors name the key (SceneError)."""
    kind = r.string("profile", "flat", choices=PROFILES)
    x0 = r.number("start", -1.0)
    length = r.number("length", 6.0, positive=True)
    x1 = x0 + length
    spacing = r.number("spacing", 0.05, positive=True, hi=length)
    if kind == "flat":
        return np.array([x0, x1]), np.zeros(2)
    if kind == "iso8608":
        c = r.string("road_class", "c", choices=ROAD_CLASSES)
        seed = r.integer("seed", 1, lo=0, hi=2 ** 32 - 1)
        x = np.linspace(x0, x1, int(np.ceil(length / spacing)) + 1)
        h, _, _ = iso8608_profile(c, seed, length)(x - x0)
        return x, h - h[0]
    at = r.number("at", x0 + 0.5 * length)
    if not x0 < at < x1:
        r.fail("at", f"must lie inside the terrain ({x0:g} .. {x1:g} m), got {at:g}")
    if kind == "bump":
        height = r.number("height", positive=True)
        lb = r.number("length_x", positive=True)
        if at + lb >= x1:
            r.fail("length_x", f"the bump ends at {at + lb:g} m, beyond the terrain's end {x1:g} m")
        n = max(int(np.ceil(lb / spacing)), 2)
        xb = at + np.linspace(0.0, lb, n + 1)
        zb = 0.5 * height * (1.0 - np.cos(2.0 * np.pi * (xb - at) / lb))
        return np.concatenate([[x0], xb, [x1]]), np.concatenate([[0.0], zb, [0.0]])
    if kind == "step":
        h = r.number("height")
        if h == 0.0:
            r.fail("height", "must be nonzero (a step of 0 is the flat profile)")
        return np.array([x0, at, at, x1]), np.array([0.0, 0.0, h, h])
    d = r.number("depth", positive=True)
    w = r.number("ditch_width", positive=True)
    if at + w >= x1:
        r.fail("ditch_width", f"the ditch ends at {at + w:g} m, beyond the terrain's end {x1:g} m")
    return np.array([x0, at, at, at + w, at + w, x1]), np.array([0.0, 0.0, -d, -d, 0.0, 0.0])


def max_height(x, z, xa, xb):
    """Highest terrain point over [xa, xb] (m): the profile's vertices inside and its
    interpolated ends (at a vertical wall, both of its levels are vertices)."""
    x, z = np.asarray(x), np.asarray(z)
    inside = z[(x >= xa) & (x <= xb)]
    return float(max(np.interp(xa, x, z), np.interp(xb, x, z), *inside))
