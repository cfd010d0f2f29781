"""The scene's `contact:` section -> ContactModel / ContactState and its time-step terms.

masters: wheel point sets on bodies; slaves: dishpan polygon surfaces on bodies (their frame:
plate top at z = 0); pairs: which master touches which slave, with parameters derived from
the data sheet's rules (wheel_pan_parameters) unless given.
"""
import numpy as np

from nposts_sim.core import model as M
from nposts_sim.core.contact import (PanGeometry, dishpan, make_contact, patch_parameters, patch_points,
                                     profile_strips, wheel_pan_parameters, wheel_points, wheel_tread)

from . import registry
from .checks import Reader

PAIR_KEYS = ("k_p", "c_p", "s_p", "mu", "k_a", "v_s", "d_max")
# The per-area penalty k_p is set for the wheel on the flat plate. On a cylindrical stop of
# radius r the tyre touches along a patch about sqrt(r / (R + r)) ~ 1/3 as long at the same
# depth (Hertz line contact, R_eff = R r / (R + r), patch 2 sqrt(2 R_eff d)): the same k_p would
# give 1/3 of the force and let the wheel sink through the 40 mm stop. Stops get 3x.
STOP_SCALE = 3.0


def parse_contact(data, bodies, source=None):
    r = Reader(data, "contact", source)
    out = {"search": r.string("search", "tree", choices=("tree", "brute_force"))}
    names = {b["name"] for b in bodies}

    def body(rr):
        n = rr.string("body")
        if n not in names:
            rr.fail("body", f"unknown body {n!r}")
        return n

    out["masters"] = []
    for m in r.items("masters"):
        if m.has("patch"):
            out["masters"].append(_patch_master(m, body))
            continue
        w = m.mapping("wheel")
        out["masters"].append({
            "name": m.string("name"), "body": body(m), "radius": w.number("radius", positive=True),
            "width": w.number("width", positive=True),
            "n_circ": w.integer("points_around", lo=8, hi=1000000),
            "n_width": w.integer("points_across", lo=1, hi=100000),
            "arc_deg": w.number("lower_arc_deg", 360.0, positive=True, hi=360.0),
            "tread": w.string("tread", "points", choices=("points", "strips"))})
        w.done()
        m.done()
    # defaults: the data sheet (config/vehicle.yaml, config/rig.yaml), read in one place and
    # registered with the scene loader (scene/registry.py: nposts_sim.rig.vehicle.contact_defaults)
    dflt = registry.defaults("contact")
    ds, ds_pan = dflt["pair"], dflt["pan"]
    out["slaves"] = []
    for s in r.items("slaves"):
        if s.has("profile"):
            out["slaves"].append(_profile_slave(s, body))
            continue
        g = s.mapping("pan", {})
        pan = PanGeometry(**{k: g.number(k, getattr(ds_pan, k), positive=True) for k in PanGeometry._fields})
        g.done()
        out["slaves"].append({"name": s.string("name"), "body": body(s),
                              "dishpan": s.string("dishpan", choices=("stops", "flat")), "pan": pan})
        s.done()
    d = r.mapping("defaults", {})
    out["defaults"] = {
        "deflection": d.number("deflection", ds["deflection"], positive=True),
        "damping_ratio": d.number("damping_ratio", ds["zeta"], nonneg=True),
        "separation_damping": d.number("separation_damping", ds["s_p"], nonneg=True, hi=1.0),
        "friction_coefficient": d.number("friction_coefficient", ds["mu"], nonneg=True),
        "stick": d.number("stick", ds["stick"], positive=True),
        "load": d.number("load", ds["load"], positive=True),
        "mass": d.number("mass", ds["mass"], positive=True),
        "slip_speed": d.number("slip_speed", dflt["slip_speed"], positive=True),
        "stiffness_scale": d.number("stiffness_scale", 1.0, positive=True),
        "stop_stiffness_scale": d.number("stop_stiffness_scale", STOP_SCALE, positive=True)}
    d.done()
    mnames = [m["name"] for m in out["masters"]]
    snames = [s["name"] for s in out["slaves"]]
    out["pairs"] = []
    for p in r.items("pairs"):
        pm, ps = p.string("master"), p.string("slave")
        if pm not in mnames:
            p.fail("master", f"unknown master surface {pm!r}")
        if ps not in snames:
            p.fail("slave", f"unknown slave surface {ps!r}")
        over = {k: p.number(k, positive=k not in ("mu", "c_p")) for k in PAIR_KEYS if p.has(k)}
        out["pairs"].append({"master": mnames.index(pm), "slave": snames.index(ps), **over})
        p.done()
    r.done()
    return out


def _patch_master(m, body):
    """A flat grid of points on a body (a track shoe's ground face), geometry.patch_points."""
    g = m.mapping("patch")
    out = {"name": m.string("name"), "body": body(m), "kind": "patch",
           "size_x": g.number("size_x", positive=True), "size_y": g.number("size_y", positive=True),
           "n_x": g.integer("points_x", lo=1, hi=10000), "n_y": g.integer("points_y", lo=1, hi=10000),
           "z": g.number("z", 0.0)}
    g.done()
    m.done()
    return out


def _profile_slave(s, body):
    """Ground from a profile polyline z(x) swept across y (geometry.profile_strips)."""
    g = s.mapping("profile")
    x = g.array("x", min_len=2)
    z = g.array("z", min_len=2)
    if len(z) != len(x):
        g.fail("z", f"expected {len(x)} values (one per x), got {len(z)}")
    if np.any(np.diff(x) < 0):
        g.fail("x", "must not decrease")
    if np.any(np.hypot(np.diff(x), np.diff(z)) <= 0):
        g.fail("x", "two consecutive points coincide")
    out = {"name": s.string("name"), "body": body(s), "kind": "profile", "x": x, "z": z,
           "width": g.number("width", positive=True), "y": g.number("y", 0.0),
           "n_y": g.integer("strips_across", 1, lo=1, hi=1000)}
    g.done()
    s.done()
    return out


def _surface(s):
    if s.get("kind") == "profile":
        return profile_strips(s["x"], s["z"], s["width"], s["y"], s["n_y"])
    return dishpan(s["dishpan"], s["pan"])


def build_contact(spec, B, limit, mobility, flags):
    """Contact builder hook for scene.build.build()."""
    c = parse_contact(spec["contact"], spec["bodies"], spec.get("source"))
    on = "contact" in spec["effects"]
    flags[M.EFF_CONTACT] = 1 if on and c["pairs"] else 0
    friction = "contact_friction" in spec["effects"]
    masters = []
    for m in c["masters"]:
        if m.get("kind") == "patch":
            pts, area = patch_points(m["size_x"], m["size_y"], m["n_x"], m["n_y"], m["z"])
            masters.append({"body": B.index[m["body"]], "points": pts, "area": area})
            continue
        # lower_arc_deg < 360: spatial points on the lower arc (they stay below the wheel
        # centre while it spins, core/contact/kernel.py "Spatial points"); 360: the whole tyre,
        # points on the wheel body turning with it
        spatial = m["arc_deg"] < 360.0
        arc = np.radians(m["arc_deg"]) if spatial else None
        # tread "points": the paper's plain points; "strips": each point carries the normal
        # penalty over its strip of tread (core/contact/kernel.py "Tread strips")
        if m["tread"] == "strips":
            tr = wheel_tread(m["radius"], m["width"], m["n_circ"], m["n_width"], arc=arc)
            masters.append({"body": B.index[m["body"]], "points": tr["points"], "area": tr["area"],
                            "shift": tr["shift"], "half": tr["half"], "spatial": spatial})
        else:
            pts, area = wheel_points(m["radius"], m["width"], m["n_circ"], m["n_width"], arc=arc)
            masters.append({"body": B.index[m["body"]], "points": pts, "area": area, "spatial": spatial})
    slaves = [{"body": B.index[s["body"]], "surface": _surface(s)} for s in c["slaves"]]
    dflt = c["defaults"]
    pairs = []
    info = []
    for p in c["pairs"]:
        m = c["masters"][p["master"]]
        rule = dict(deflection=dflt["deflection"], zeta=dflt["damping_ratio"], s_p=dflt["separation_damping"],
                    mu=dflt["friction_coefficient"], stick=dflt["stick"], load=dflt["load"], mass=dflt["mass"])
        par = patch_parameters(area=m["size_x"] * m["size_y"], **rule) if m.get("kind") == "patch" else \
            wheel_pan_parameters(n_circ=m["n_circ"], n_width=m["n_width"], radius=m["radius"],
                                 width=m["width"], spatial=m["arc_deg"] < 360.0,
                                 strips=m["tread"] == "strips", **rule)
        par["k_p"] *= dflt["stiffness_scale"]
        par["v_s"] = dflt["slip_speed"]
        for k in PAIR_KEYS:
            if k in p:
                par[k] = p[k]
        if not friction:
            par["mu"] = 0.0
        pairs.append({"master": p["master"], "slave": p["slave"], **{k: par[k] for k in PAIR_KEYS},
                      "k_tag": (1.0, dflt["stop_stiffness_scale"], 1.0)})
        info.append(par)
        if flags[M.EFF_CONTACT]:
            _add_limit(limit, B, mobility, masters, slaves, pairs[-1], par, m)
    cm, cs = make_contact(masters, slaves, pairs, use_tree=c["search"] == "tree")
    return cm, cs, {"contact_pairs": info, "contact_spec": c}


def _add_limit(limit, B, mobility, masters, slaves, pair, par, m):
    """Normal penalty (k_p S0, c_p S0) along z at the wheel's bottom, asperity spring k_a S0
    and Coulomb slope mu N / v_s tangentially (N = 2 x static load for dynamic loading)."""
    bm = masters[pair["master"]]["body"]
    r = np.array([0.0, 0.0, m["z"] if m.get("kind") == "patch" else -m["radius"]])
    W = mobility(bm, r)
    n = np.array([0.0, 0.0, 1.0])
    t = np.array([1.0, 0.0, 0.0])
    lam_n = float(n @ W @ n)
    lam_t = float(max(t @ W @ t, np.array([0, 1.0, 0]) @ W @ np.array([0, 1.0, 0])))
    bm = bm if lam_n > 0 else -1
    S0 = par["S0"] * 1.5   # patch grows under dynamic load
    k_n = pair["k_p"] * S0
    c_n = pair["c_p"] * S0
    k_t = pair["k_a"] * S0
    c_t = pair["mu"] * 2.0 * par["load"] / pair["v_s"]
    name = f"contact {B.names[bm]!r}"
    # the pan's body: a prescribed post has no mobility, a hydraulic post its moving mass
    sb = slaves[pair["slave"]]["body"]
    lam_s = float(n @ mobility(sb, np.zeros(3)) @ n)
    limit.add(bm, sb if lam_s > 0 else -1, name + " normal", k_n, c_n, lam_n, lam_s)
    limit.add(bm, -1, name + " friction", k_t, c_t, lam_t, 0.0)
