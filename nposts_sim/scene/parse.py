"""Scene dict -> validated, normalised spec (plain dicts of numpy values).

Everything geometric is given in world coordinates at the initial configuration; the builder
turns it into body-local data. Every problem raises SceneError(key path, problem).
"""
import numpy as np

from nposts_sim.core.effects import EFFECTS as EFFECT_TABLE

from .beams import expand_beams
from .bricks import expand_blocks
from .checks import MAX_COORD, MAX_SPEED, MAX_SPIN, Reader, body_ref
from .elements import BY_TYPE, ELEMENT_TYPES, KINDS
from .errors import SceneError

JOINT_TYPES = ("spherical", "revolute", "cylindrical", "prismatic", "fixed", "point_on_line")
MOTION_TYPES = ("fixed", "harmonic", "ramp", "table", "external")
STANDARD_GRAVITY = 9.81   # m/s^2, the default gravity (down, -z)
MAX_INERTIA_SCALING = 1e4   # inertia_scaling factor cap: the dt gain saturates near 100 (the
                            # mass's own mobility 1/m then dominates); larger is a typo
# the effects a scene may name (core/effects.py: the table, in flag order)
EFFECTS = tuple(e.name for e in EFFECT_TABLE if e.selectable)


def _rotation(r, key):
    if not r.has(key):
        r.raw(key, None)
        return np.eye(3)
    v = r.raw(key)
    if isinstance(v, dict):
        m = r.mapping(key)
        axis = m.array("axis", (3,), unit=True)
        ang = m.number("angle")
        m.done()
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        return np.eye(3) + np.sin(ang) * k + (1 - np.cos(ang)) * k @ k
    R = r.array(key, (3, 3))
    if np.max(np.abs(R.T @ R - np.eye(3))) > 1e-6 or np.linalg.det(R) < 0:
        r.fail(key, "not a proper rotation matrix (R^T R = I, det R = +1, to 1e-6)")
    return R


def _inertia(r, key):
    v = r.raw(key)
    try:
        a = np.array(v, dtype=float) if not isinstance(v, (dict, str, bool)) else None
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape not in ((3,), (3, 3)):
        r.fail(key, "expected [Ixx, Iyy, Izz] (principal) or a 3x3 matrix")
    I = np.diag(a) if a.shape == (3,) else a
    if not np.all(np.isfinite(I)):
        r.fail(key, "contains a non-finite value")
    if np.max(np.abs(I - I.T)) > 1e-9 * max(1.0, np.max(np.abs(I))):
        r.fail(key, "inertia tensor is not symmetric")
    ev = np.linalg.eigvalsh(I)
    if ev[0] <= 0:
        r.fail(key, f"inertia tensor is not positive definite (eigenvalues {ev.round(6).tolist()})")
    p = np.sort(ev)
    if p[0] + p[1] < p[2] * (1 - 1e-9):
        r.fail(key, "principal moments violate the triangle inequality (not a physical body)")
    return I


def _body(r, i):
    b = {"name": r.string("name")}
    b["fixed"] = r.boolean("fixed", False)
    b["kind"] = r.string("kind", "rigid", choices=("rigid", "point"))
    b["position"] = r.array("position", (3,), default=[0.0, 0.0, 0.0], limit=MAX_COORD)
    b["rotation"] = _rotation(r, "rotation")
    b["velocity"] = r.array("velocity", (3,), default=[0.0, 0.0, 0.0], limit=MAX_SPEED)
    b["angular_velocity"] = r.array("angular_velocity", (3,), default=[0.0, 0.0, 0.0],
                                    limit=MAX_SPIN)
    if b["fixed"]:
        b["mass"] = r.number("mass", 1.0, positive=True)
        b["inertia"] = _inertia(r, "inertia") if r.has("inertia") else np.eye(3)
        r.raw("inertia", None)
    else:
        b["mass"] = r.number("mass", positive=True, hi=1e12)
        if b["kind"] == "rigid":
            b["inertia"] = _inertia(r, "inertia")
        else:
            r.raw("inertia", None)
            b["inertia"] = np.zeros((3, 3))
    b["inertia_given"] = b["inertia"]
    b["inertia_scaling"] = None
    if r.has("inertia_scaling"):
        if b["fixed"] or b["kind"] != "rigid":
            r.fail("inertia_scaling", "only a free rigid body's inertia can be scaled")
        s = r.mapping("inertia_scaling")
        axis = s.array("axis", (3,), unit=True)
        factor = s.number("factor", lo=1.0, hi=MAX_INERTIA_SCALING)
        s.done()
        b["inertia_scaling"] = {"axis": axis, "factor": factor}
        b["inertia"] = scale_inertia_perpendicular(b["inertia"], b["rotation"].T @ axis, factor)
    r.done()
    return b


def scale_inertia_perpendicular(I, a, factor):
    """Selective inertia scaling: the body-frame inertia I with its block perpendicular to the
    unit axis a (body frame) multiplied by factor; the moment about a (a^T I a) and the
    products coupling a to the perpendicular plane are kept. For factor >= 1 the result stays
    positive definite (its Schur complement about a grows); it may break the triangle
    inequality, which is intended: it is a numerical device, not a physical body."""
    a = np.asarray(a, float) / np.linalg.norm(a)
    P = np.eye(3) - np.outer(a, a)
    return I + (factor - 1.0) * P @ I @ P


def _joint(r, bodies):
    j = {"name": r.string("name"), "type": r.string("type", choices=JOINT_TYPES)}
    for k in ("body1", "body2"):
        j[k] = body_ref(r, k, bodies)
    if j["body1"] == j["body2"]:
        r.fail("body2", "a joint must connect two different bodies")
    j["point"] = r.array("point", (3,), limit=MAX_COORD)
    j["axis"] = r.array("axis", (3,), default=[0.0, 0.0, 1.0], unit=True)
    j["stiffness"] = r.number("stiffness", 1e8, positive=True)
    j["damping"] = r.number("damping", None, nonneg=True) if r.has("damping") else None
    r.raw("damping", None)
    j["span"] = r.number("span", 0.2, positive=True)
    r.done()
    return j


def _element(r, bodies):
    e = {"name": r.string("name"), "type": r.string("type", choices=ELEMENT_TYPES)}
    BY_TYPE[e["type"]].parse(r, e, bodies)     # scene/elements.py: one module per element
    r.done()
    return e


def _load(r, bodies):
    ld = {"body": body_ref(r, "body", bodies)}
    ld["force"] = r.array("force", (3,), default=[0.0, 0.0, 0.0])
    ld["moment"] = r.array("moment", (3,), default=[0.0, 0.0, 0.0])
    ld["ramp"] = r.number("ramp", 0.0, nonneg=True)
    r.done()
    return ld


def _motion(r, bodies):
    p = {"body": body_ref(r, "body", bodies)}
    p["axis"] = r.array("axis", (3,), default=[0.0, 0.0, 1.0], unit=True)
    m = r.mapping("motion", {"type": "fixed"})
    p["type"] = m.string("type", choices=MOTION_TYPES)
    if p["type"] == "harmonic":
        p["amplitude"] = m.number("amplitude")
        p["frequency"] = m.number("frequency", positive=True)
        p["phase"] = m.number("phase", 0.0)
    elif p["type"] == "ramp":
        p["height"] = m.number("height")
        p["start"] = m.number("start", 0.0, nonneg=True)
        p["rise"] = m.number("rise", positive=True)
    elif p["type"] == "table":
        p["t"] = m.array("t", min_len=2)
        p["s"] = m.array("s", min_len=2)
        if p["t"].shape != p["s"].shape:
            m.fail("s", "must have as many values as t")
        if np.any(np.diff(p["t"]) <= 0):
            m.fail("t", "must be strictly increasing")
    m.done()
    r.done()
    return p


def _solver(r):
    s = {}
    dt = r.raw("dt", "auto")
    if dt != "auto":
        s["dt"] = r.number("dt", positive=True)
    else:
        s["dt"] = None
    s["force_dt"] = r.boolean("force_dt", False)
    s["safety"] = r.number("safety", 0.8, positive=True, hi=1.0)
    s["energy_bound"] = r.number("energy_bound", 0.05, nonneg=True)
    s["max_speed"] = r.number("max_speed", 100.0, positive=True)
    s["max_spin"] = r.number("max_spin", 2000.0, positive=True)
    s["output_rate"] = r.number("output_rate", 200.0, positive=True)
    r.done()
    return s


def parse_scene(data, source=None, extra_sections=()):
    """Validate a scene mapping. extra_sections: top-level keys handled by other parsers
    (e.g. 'contact', 'rig'); they are passed through untouched."""
    data = expand_blocks(expand_beams(data, source), source)
    r = Reader(data, "", source)
    scene = {"name": r.string("name", "scene"), "source": source, "_parsed": True}
    scene["gravity"] = r.array("gravity", (3,), default=[0.0, 0.0, -STANDARD_GRAVITY])
    scene["bodies"] = [_body(b, i) for i, b in enumerate(r.items("bodies"))]
    if not scene["bodies"]:
        r.fail("bodies", "a scene needs at least one body")
    names = [b["name"] for b in scene["bodies"]]
    _unique(r, "bodies", names)
    scene["joints"] = [_joint(j, names) for j in r.items("joints")]
    scene["elements"] = [_element(e, names) for e in r.items("elements")]
    _unique(r, "joints/elements", [j["name"] for j in scene["joints"] + scene["elements"]])
    scene["prescribed"] = [_motion(p, names) for p in r.items("prescribed")]
    scene["loads"] = [_load(ld, names) for ld in r.items("loads")]
    driven = [p["body"] for p in scene["prescribed"]]
    if len(set(driven)) != len(driven):
        r.fail("prescribed", "a body is driven by two prescribed motions")
    for b in scene["bodies"]:
        if b["fixed"] and b["name"] in driven:
            r.fail("prescribed", f"body {b['name']!r} is fixed and also driven")
    scene["has_contact"] = bool(r.has("contact"))
    if r.has("hydraulics"):
        from .hydraulics import parse_hydraulics
        scene["hydraulics"] = parse_hydraulics(r.raw("hydraulics"), scene["prescribed"], source)
    present = _present_effects(scene)
    if r.has("effects"):
        eff = r.raw("effects")
        if not isinstance(eff, list) or not all(isinstance(e, str) for e in eff):
            r.fail("effects", "expected a list of effect names")
        for e in eff:
            if e not in EFFECTS:
                r.fail("effects", f"unknown effect {e!r} (known: {', '.join(EFFECTS)})")
        scene["effects"] = [e for e in EFFECTS if e in eff]
    else:
        scene["effects"] = present
    scene["solver"] = _solver(r.mapping("solver", {}))
    for key in extra_sections:
        if r.has(key):
            scene[key] = r.raw(key)
    r.done()
    return scene


def _unique(r, what, names):
    seen = set()
    for n in names:
        if n in seen:
            r.fail(what, f"duplicate name {n!r}")
        seen.add(n)


def _present_effects(scene):
    eff = ["gravity"]
    if scene["joints"]:
        eff.append("joints")
    if scene.get("has_contact"):
        eff += ["contact", "contact_friction"]
    if scene.get("hydraulics"):
        eff.append("hydraulics")
    for kind in KINDS:                          # scene/elements.py
        elems = [e for e in scene["elements"] if e["type"] == kind.type]
        if elems:
            eff += [kind.effect] + kind.implies(elems)
    if scene["loads"]:
        eff.append("loads")
    return [e for e in EFFECTS if e in eff]


__all__ = ["parse_scene", "SceneError"]
