"""Linear springs (effect "linear_springs", core/linspring.py): tabulated force along an axis
fixed in body 1, tabulated damping (effect "damping") and travel stops; a strut's spring and
damper. Scene entry -> spec -> ls_* arrays."""
import numpy as np

from nposts_sim.core.tables import cumulative_integral

from .checks import MAX_COORD, body_ref
from .springs import damped, damping, load_curve, padded_table, spring_arrays, stops

TYPE, EFFECT = "linear_spring", "linear_springs"


def parse(r, e, bodies):
    """linear_spring: travel s = (p2 - p1) . axis (axis fixed in body1, world at the initial
    configuration), tabulated force F(s) (N, positive pushes s up) or a linear stiffness about
    free_length, damping table {rate (m/s), force (N)} or a coefficient, stops on s (m)."""
    for k in ("body1", "body2"):
        e[k] = body_ref(r, k, bodies)
    e["point1"] = r.array("point1", (3,), limit=MAX_COORD)
    e["point2"] = r.array("point2", (3,), limit=MAX_COORD)
    e["axis"] = r.array("axis", (3,), unit=True)
    e["force"] = load_curve(r, "force", "travel", "force", "free_length")
    e["damping"] = damping(r, "rate", "force")
    e["stops"] = stops(r)
    return e


def implies(elems):
    """The effects these springs use besides their own."""
    return ["damping"] if damped(elems) else []


def arrays(lss, ctx):
    """ls_* arrays of the linear springs (core/linspring.py); each enters the stable-step
    estimate with its steepest force slope + stop stiffness and damping slope + stop damping
    on the two bodies' translational mobilities along its axis at its points."""
    B, free = ctx.B, ctx.free
    out = spring_arrays("ls_", lss, "force", ("r1", "r2", "a1"), ("lo", "hi", "sk", "sc"))
    for i, e in enumerate(lss):
        i1, out["ls_r1"][i] = B.local(e["body1"], e["point1"])
        i2, out["ls_r2"][i] = B.local(e["body2"], e["point2"])
        a = e["axis"]
        out["ls_b1"][i], out["ls_b2"][i] = i1, i2
        out["ls_a1"][i] = B.R[i1].T @ a
        kx, ky = e["force"]
        padded_table(out, "ls_k", i, kx, ky)
        out["ls_kc"][i, :len(kx)] = cumulative_integral(kx, ky)
        dx, dy = e["damping"]
        padded_table(out, "ls_d", i, dx, dy)
        k = float(np.max(np.abs(np.diff(ky) / np.diff(kx))))
        c = float(np.max(np.diff(dy) / np.diff(dx))) if "damping" in ctx.eff else 0.0
        st = e["stops"]
        if st:
            out["ls_lo"][i], out["ls_hi"][i] = st["lower"], st["upper"]
            out["ls_sk"][i], out["ls_sc"][i] = st["stiffness"], st["damping"]
            k += st["stiffness"]
            c += st["damping"]
        else:
            out["ls_lo"][i], out["ls_hi"][i] = -np.inf, np.inf
        l1 = ctx.lam_of(i1, e["point2"] - B.x[i1], a)
        l2 = ctx.lam_of(i2, e["point2"] - B.x[i2], a)
        ctx.limit.add(i1 if free[i1] else -1, i2 if free[i2] else -1,
                      f"linear spring {e['name']!r}", k, c, l1, l2)
    return out


def init(state, lss):
    """The initial travel, recorded."""
    for i, e in enumerate(lss):
        state.ls_out[i, 0] = (e["point2"] - e["point1"]) @ e["axis"]
