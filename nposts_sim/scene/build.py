"""Validated scene spec -> core Model arrays, initial State, names and the stable dt."""
from dataclasses import dataclass, field

import numpy as np

from nposts_sim.core import hydraulics as hyd_const
from nposts_sim.core import model as M
from nposts_sim.core.effects import flag
from nposts_sim.core.timestep import Limit, point_mobility

from .beams import _perp
from .elements import KINDS, BuildContext, of_type
from .errors import SceneError

DEFAULT_PIN_ZETA = 0.2  # penalty joint damping, fraction of critical, when not given


@dataclass
class Built:
    model: M.Model
    state: M.State
    body_names: list
    joint_names: list          # one per joint (pins map to joints via pin_joint)
    pin_joint: np.ndarray      # (npin,) joint index of each pin
    rs_names: list
    truss_names: list
    thick_names: list          # thick beams, in fb_* order
    thin_names: list           # thin beams, in tb_* order
    brick_names: list          # bricks, in br_* order
    pr_names: list             # driven body names, in prescribed order
    motions: list              # prescribed motion specs (same order)
    dt: float
    dt_limit: float            # stable estimate including the safety factor
    dt_body: str
    dt_element: str
    dt_table: list
    effects: list
    extra: dict = field(default_factory=dict)


def _skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


class _Bodies:
    def __init__(self, spec):
        self.names = [b["name"] for b in spec["bodies"]]
        self.index = {n: i for i, n in enumerate(self.names)}
        self.x = np.array([b["position"] for b in spec["bodies"]])
        self.R = np.array([b["rotation"] for b in spec["bodies"]])

    def local(self, name, p_world):
        i = self.index[name]
        return i, self.R[i].T @ (p_world - self.x[i])

    def local_dir(self, name, d_world):
        i = self.index[name]
        return self.R[i].T @ d_world


def build(spec, dt=None, force_dt=None, contact_builder=None):
    """Build arrays. contact_builder(spec, bodies, limit) -> (cm, cs, extra) adds contact."""
    B = _Bodies(spec)
    bodies = spec["bodies"]
    nb = len(bodies)
    eff = set(spec["effects"])
    driven = {p["body"]: p for p in spec["prescribed"]}
    motions = list(spec["prescribed"])
    for b in bodies:
        if b["fixed"]:
            motions.append({"body": b["name"], "axis": np.array([0.0, 0.0, 1.0]), "type": "fixed"})
            driven[b["name"]] = motions[-1]
    mass = np.array([b["mass"] for b in bodies])
    inertia = np.array([b["inertia"] for b in bodies])
    rigid = np.array([1 if b["kind"] == "rigid" else 0 for b in bodies], dtype=np.int64)
    free = np.array([0 if b["name"] in driven else 1 for b in bodies], dtype=np.int64)
    inv_mass = np.where(free == 1, 1.0 / mass, 0.0)
    inv_inertia = np.zeros((nb, 3, 3))
    for i in range(nb):
        if free[i] and rigid[i]:
            inv_inertia[i] = np.linalg.inv(inertia[i])
    # mobility helpers (world frame, initial configuration)
    inv_I_world = np.array([B.R[i] @ inv_inertia[i] @ B.R[i].T for i in range(nb)])
    # hydraulic posts are prescribed bodies that move along their axis with a finite mass
    from .hydraulics import hydraulic_inverse_mass
    hyd_im = hydraulic_inverse_mass(spec, B.index, mass) if "hydraulics" in eff else {}
    hyd_axis = {B.index[p["body"]]: np.asarray(p["axis"], float) for p in spec["prescribed"]}

    def mobility(i, r_world):
        if i in hyd_im:
            a = hyd_axis[i]
            return hyd_im[i] * np.outer(a, a)
        return point_mobility(inv_mass[i], inv_I_world[i], r_world)

    limit = Limit(nb)

    def lam_of(i, r_world, n=None, angular=False):
        """Largest mobility of body i at point r (along n if given); 0 if not free.
        angular: the rotational mobility about the world axis n instead."""
        if i < 0 or not (free[i] or i in hyd_im):
            return 0.0
        if angular:
            return float(n @ inv_I_world[i] @ n)
        W = mobility(i, r_world)
        return float(n @ W @ n) if n is not None else float(np.max(np.linalg.eigvalsh(W)))
    pins = {k: [] for k in ("b1", "b2", "r1", "r2", "axis", "k", "c")}
    pin_joint = []
    joint_names = []
    if "joints" in eff:
        for ji, j in enumerate(spec["joints"]):
            joint_names.append(j["name"])
            a = j["axis"]
            p = j["point"]
            h = 0.5 * j["span"]
            u = _perp(a)
            full, line = np.zeros(3), B.local_dir(j["body1"], a)
            layout = {
                "spherical": [(p, full)],
                "revolute": [(p + h * a, full), (p - h * a, full)],
                "cylindrical": [(p + h * a, line), (p - h * a, line)],
                "prismatic": [(p + h * a, line), (p - h * a, line), (p + 2 * h * u, line)],
                "fixed": [(p, full), (p + 2 * h * a, full), (p + 2 * h * u, full)],
                "point_on_line": [(p, line)],
            }[j["type"]]
            for pw, ax in layout:
                i1, r1 = B.local(j["body1"], pw)
                i2, r2 = B.local(j["body2"], pw)
                l1 = lam_of(i1, pw - B.x[i1])
                l2 = lam_of(i2, pw - B.x[i2])
                lam = l1 + l2
                k = j["stiffness"]
                c = j["damping"]
                if c is None:
                    c = 2 * DEFAULT_PIN_ZETA * np.sqrt(k / lam) if lam > 0 else 0.0
                for key, val in zip(("b1", "b2", "r1", "r2", "axis", "k", "c"),
                                    (i1, i2, r1, r2, ax, k, c)):
                    pins[key].append(val)
                pin_joint.append(ji)
                limit.add(i1, i2, f"joint {j['name']!r} ({j['type']} penalty)", k, c, l1, l2)
    # the force elements, one module each, in the table's order (scene/elements.py)
    ctx = BuildContext(spec, B, lam_of, limit, inv_I_world, free, eff)
    elems = {k.type: of_type(spec, k, eff) for k in KINDS}
    arrays = {}
    for k in KINDS:
        arrays.update(k.arrays(elems[k.type], ctx))
    lds = spec.get("loads", []) if "loads" in eff else []
    loads = {"ld_body": np.array([B.index[ld["body"]] for ld in lds], dtype=np.int64),
             "ld_f": np.array([ld["force"] for ld in lds], dtype=float).reshape(-1, 3),
             "ld_m": np.array([ld["moment"] for ld in lds], dtype=float).reshape(-1, 3),
             "ld_ramp": np.array([ld["ramp"] for ld in lds], dtype=float)}
    npr = len(motions)
    pr_body = np.array([B.index[p["body"]] for p in motions], dtype=np.int64)
    pr_axis = np.array([p["axis"] for p in motions]).reshape(npr, 3)
    pr_base = np.array([B.x[B.index[p["body"]]] for p in motions]).reshape(npr, 3)

    flags = np.zeros(M.NEFF, dtype=np.int64)
    for e in eff:
        flags[M.EFFECT_NAMES.index(e)] = 1     # core/effects.py: the flag of each name
    if not pins["b1"]:
        flags[M.EFF_PINS] = 0
    for k in KINDS:                            # an element type the scene lacks: flag off
        if not elems[k.type]:
            flags[flag(k.effect)] = 0
    if not lds:
        flags[M.EFF_LOADS] = 0

    if not spec.get("hydraulics"):
        flags[M.EFF_HYDRAULICS] = 0
    hm = hs = None
    if flags[M.EFF_HYDRAULICS]:
        from .hydraulics import build_hydraulics
        hm, hs, hyd_info = build_hydraulics(spec, B.index, [p["body"] for p in motions],
                                            pr_axis, mass, spec["gravity"])

    cm = cs = None
    extra = {}
    if contact_builder is not None:
        cm, cs, extra = contact_builder(spec, B, limit, mobility, flags)

    solver = spec["solver"]
    dt_lim, dt_body, dt_elem, table = limit.result(B.names, solver["safety"])
    want = dt if dt is not None else solver["dt"]
    forced = solver["force_dt"] if force_dt is None else force_dt
    if want is None:
        if not np.isfinite(dt_lim):
            raise SceneError("solver.dt", "no element limits the time step: give solver.dt")
        if not dt_lim > 0.0:
            raise SceneError("solver.dt", f"the stable time step estimate is {dt_lim:.3g} s (set "
                             f"by {dt_elem} on body {dt_body!r}): a mass, inertia or stiffness "
                             "there is out of any physical range", spec.get("source"))
        want = dt_lim
    elif want > dt_lim and not forced:
        raise SceneError("solver.dt", f"dt = {want:.3g} s exceeds the stable estimate "
                         f"{dt_lim:.3g} s set by {dt_elem} on body {dt_body!r}; "
                         "lower it or set solver.force_dt: true", spec.get("source"))
    # an integer number of steps per output sample
    period = 1.0 / solver["output_rate"]
    n = max(1, int(np.ceil(period / want - 1e-9)))
    dt_final = period / n if want <= period else want
    if hm is not None:     # the actuators' own stable substep, a whole number per step
        hm.sp[hyd_const.SP_NSUB] = max(1, int(np.ceil(dt_final / hyd_info["substep_max_s"] - 1e-9)))
        hyd_info["substeps"] = int(hm.sp[hyd_const.SP_NSUB])
        hyd_info["substep_s"] = dt_final / hyd_info["substeps"]
        extra["hydraulics_info"] = hyd_info
    par = np.zeros(M.NPAR)
    par[M.PAR_DT] = dt_final
    par[M.PAR_ENERGY_BOUND] = solver["energy_bound"]
    par[M.PAR_VMAX] = solver["max_speed"]
    par[M.PAR_WMAX] = solver["max_spin"]
    # implicit damping needs dt: scale is stored per element (rs_dimp) and uses par dt
    i64 = lambda v: np.array(v, dtype=np.int64).reshape(-1)  # noqa: E731
    f3 = lambda v: np.array(v, dtype=float).reshape(-1, 3)  # noqa: E731
    f1 = lambda v: np.array(v, dtype=float).reshape(-1)  # noqa: E731
    rss, lss, fbs = elems["rotational_spring"], elems["linear_spring"], elems["thick_beam"]
    model = M.Model(
        mass=mass, inv_mass=inv_mass, inertia=inertia, inv_inertia=inv_inertia, rigid=rigid,
        free=free, gravity=np.array(spec["gravity"], dtype=float),
        pr_body=pr_body, pr_axis=pr_axis, pr_base=pr_base,
        pin_b1=i64(pins["b1"]), pin_b2=i64(pins["b2"]), pin_r1=f3(pins["r1"]),
        pin_r2=f3(pins["r2"]), pin_axis=f3(pins["axis"]), pin_k=f1(pins["k"]), pin_c=f1(pins["c"]),
        **arrays, **loads, eff=flags, par=par)
    state = M.empty_state(nb, npr, len(pins["b1"]), len(rss), len(fbs), len(lss))
    state.x[:] = B.x
    state.R[:] = B.R
    state.v[:] = np.array([b["velocity"] for b in bodies])
    state.w[:] = np.array([b["angular_velocity"] for b in bodies]) * rigid[:, None]
    for k in KINDS:
        k.init(state, elems[k.type])
    names = {t: [e["name"] for e in es] for t, es in elems.items()}
    extra["linear_spring_names"] = names["linear_spring"]
    return Built(model=model, state=state, body_names=B.names, joint_names=joint_names,
                 pin_joint=np.array(pin_joint, dtype=np.int64), rs_names=names["rotational_spring"],
                 truss_names=names["truss"], thick_names=names["thick_beam"],
                 thin_names=names["thin_beam"], brick_names=names["brick"],
                 pr_names=[p["body"] for p in motions],
                 motions=motions, dt=dt_final, dt_limit=dt_lim, dt_body=dt_body,
                 dt_element=dt_elem, dt_table=table, effects=sorted(eff),
                 extra=dict(extra, contact=(cm, cs), hydraulics=(hm, hs)))
