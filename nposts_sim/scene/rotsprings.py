"""Rotational springs (effect "rotational_springs", core/rotspring.py): tabulated torque
about an axis fixed in body 1, damping (explicit or implicit), joint friction and angle stops
(the effects "damping", "friction", "stops"). Scene entry -> spec -> rs_* arrays."""
import numpy as np

from nposts_sim.core.tables import cumulative_integral

from .beams import _perp
from .checks import body_ref
from .errors import SceneError
from .springs import damped, damping, load_curve, padded_table, spring_arrays, stops

TYPE, EFFECT = "rotational_spring", "rotational_springs"


def parse(r, e, bodies):
    for k in ("body1", "body2"):
        e[k] = body_ref(r, k, bodies)
    e["axis"] = r.array("axis", (3,), unit=True)
    e["angle"] = r.number("angle", 0.0)
    e["reference"] = r.array("reference", (3,), default=None)
    e["torque"] = load_curve(r, "torque", "angle", "torque", "free_angle")
    e["damping"] = damping(r, "rate", "moment")
    e["damping_mode"] = r.string("damping_mode", "explicit", choices=("explicit", "implicit"))
    f = r.mapping("friction", None)
    if f is not None:
        e["friction"] = {"moment": f.number("moment", positive=True),
                         "stiffness": f.number("stiffness", positive=True),
                         "slip_rate": f.number("slip_rate", 0.01, positive=True)}
        f.done()
    else:
        e["friction"] = None
    e["stops"] = stops(r)
    return e


def implies(elems):
    """The effects these springs use besides their own."""
    return ((["damping"] if damped(elems) else []) + (["friction"] if any(e["friction"] for e in elems) else [])
            + (["stops"] if any(e["stops"] for e in elems) else []))


def arrays(rss, ctx):
    """rs_* arrays; each spring enters the stable step with its steepest torque slope (+
    friction and stop stiffness) and its damping (explicit only) on the two bodies' rotational
    mobilities about its axis."""
    B, eff, free, inv_I_world, limit = ctx.B, ctx.eff, ctx.free, ctx.inv_I_world, ctx.limit
    out = spring_arrays("rs_", rss, "torque", ("a1", "u1", "u2"),
                        ("th0", "fm", "fk", "fvs", "lo", "hi", "sk", "sc"))
    out["rs_dimp"] = np.zeros(len(rss), dtype=np.int64)
    for i, e in enumerate(rss):
        i1, i2 = B.index[e["body1"]], B.index[e["body2"]]
        a = e["axis"]
        ref = e["reference"]
        u = _perp(a) if ref is None else ref - (ref @ a) * a
        if np.linalg.norm(u) < 1e-9:
            raise SceneError(f"elements.{e['name']}.reference", "must not be parallel to the axis")
        u = u / np.linalg.norm(u)
        out["rs_b1"][i], out["rs_b2"][i] = i1, i2
        out["rs_a1"][i] = B.R[i1].T @ a
        out["rs_u1"][i] = B.R[i1].T @ u
        out["rs_u2"][i] = B.R[i2].T @ u
        out["rs_th0"][i] = e["angle"]
        kx, ky = e["torque"]
        padded_table(out, "rs_k", i, kx, ky)
        out["rs_kc"][i, :len(kx)] = cumulative_integral(kx, ky)
        dx, dy = e["damping"]
        padded_table(out, "rs_d", i, dx, dy)
        l1 = float(a @ inv_I_world[i1] @ a) if free[i1] else 0.0
        l2 = float(a @ inv_I_world[i2] @ a) if free[i2] else 0.0
        k = float(np.max(np.abs(np.diff(ky) / np.diff(kx)))) if len(kx) > 1 else 0.0
        c = 0.0
        if "damping" in eff:
            slope = float(np.max(np.diff(dy) / np.diff(dx)))
            if e["damping_mode"] == "implicit":
                out["rs_dimp"][i] = 1   # unconditionally stable: left out of the dt limit
            else:
                c += slope
        f = e["friction"]
        if f and "friction" in eff:
            out["rs_fm"][i], out["rs_fk"][i], out["rs_fvs"][i] = (
                f["moment"], f["stiffness"], f["slip_rate"])
            k += f["stiffness"]
            c += f["moment"] / f["slip_rate"]
        s = e["stops"]
        if s and "stops" in eff:
            out["rs_lo"][i], out["rs_hi"][i] = s["lower"], s["upper"]
            out["rs_sk"][i], out["rs_sc"][i] = s["stiffness"], s["damping"]
            k += s["stiffness"]
            if e["damping_mode"] != "implicit":
                c += s["damping"]
        else:
            out["rs_lo"][i], out["rs_hi"][i] = -np.inf, np.inf
        limit.add(i1 if free[i1] else -1, i2 if free[i2] else -1,
                  f"rotational spring {e['name']!r}", k, c, l1, l2)
    return out


def init(state, rss):
    """The initial angle: the friction anchor and the recorded angle."""
    for i, e in enumerate(rss):
        state.rs_anchor[i] = e["angle"]
        state.rs_out[i, 0] = e["angle"]
