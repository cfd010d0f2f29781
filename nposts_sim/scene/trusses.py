"""Trusses (effect "trusses", core/springs.py): axial spring-dampers between two body points,
optionally tension-only (straps, the rig's harness). Scene entry -> spec -> tr_* arrays."""
import numpy as np

from .checks import MAX_COORD, body_ref

TYPE, EFFECT = "truss", "trusses"


def parse(r, e, bodies):
    for k in ("body1", "body2"):
        e[k] = body_ref(r, k, bodies)
    e["point1"] = r.array("point1", (3,), limit=MAX_COORD)
    e["point2"] = r.array("point2", (3,), limit=MAX_COORD)
    e["stiffness"] = r.number("stiffness", nonneg=True)
    e["damping"] = r.number("damping", 0.0, nonneg=True)
    e["length"] = r.number("length", None, nonneg=True) if r.has("length") else None
    r.raw("length", None)
    e["tension_only"] = r.boolean("tension_only", False)
    return e


def arrays(elems, ctx):
    """tr_* arrays; each truss enters the stable step with its stiffness and damping on the
    two bodies' mobilities along its line."""
    B, cols = ctx.B, {k: [] for k in ("b1", "b2", "r1", "r2", "k", "c", "l0", "ten")}
    for e in elems:
        i1, r1 = B.local(e["body1"], e["point1"])
        i2, r2 = B.local(e["body2"], e["point2"])
        d = e["point2"] - e["point1"]
        ln = float(np.linalg.norm(d))
        l0 = ln if e["length"] is None else e["length"]
        n = d / ln if ln > 0 else np.array([0, 0, 1.0])
        l1 = ctx.lam_of(i1, e["point1"] - B.x[i1], n)
        l2 = ctx.lam_of(i2, e["point2"] - B.x[i2], n)
        for key, val in zip(cols, (i1, i2, r1, r2, e["stiffness"], e["damping"], l0,
                                   1 if e["tension_only"] else 0)):
            cols[key].append(val)
        ctx.limit.add(i1, i2, f"truss {e['name']!r}", e["stiffness"], e["damping"], l1, l2)
    i64 = lambda v: np.array(v, dtype=np.int64).reshape(-1)  # noqa: E731
    f3 = lambda v: np.array(v, dtype=float).reshape(-1, 3)  # noqa: E731
    f1 = lambda v: np.array(v, dtype=float).reshape(-1)  # noqa: E731
    return {"tr_b1": i64(cols["b1"]), "tr_b2": i64(cols["b2"]), "tr_r1": f3(cols["r1"]),
            "tr_r2": f3(cols["r2"]), "tr_k": f1(cols["k"]), "tr_c": f1(cols["c"]),
            "tr_l0": f1(cols["l0"]), "tr_tension": i64(cols["ten"])}
