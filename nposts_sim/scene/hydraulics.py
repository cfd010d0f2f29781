"""The scene's `hydraulics:` section -> HydModel / HydState, the hydraulic substep and the
posts' finite mass for the main time step.

    hydraulics:
      station:    {supply_pressure_Pa: ..., ...}      # overrides config/hydraulics.yaml
      actuator:   {piston_area_m2: ..., ...}           # defaults for every actuator
      servo:      {kp_per_m: ..., ...}
      interlocks: {displacement_limit_m: ..., ...}
      actuators:
        - body: post_L1                                # a prescribed body (motion: external)
          actuator: {...}                              # optional per-actuator overrides
Every key of config/hydraulics.yaml may be given; unknown keys and bad values raise
SceneError naming the key path.
"""
import math

import numpy as np

from nposts_sim.core import hydraulics as H

from .checks import Reader

GROUPS = ("actuator", "servo", "interlocks")
# keys that must be > 0 (else >= 0); valve_order is 1 or 2
_NONNEG = {"leakage_m3_per_s_Pa", "seal_damping_Nspm", "kd_s_per_m", "ki_per_m_s",
           "kff_s_per_m", "kdp_per_Pa", "dp_highpass_s", "cushion_damping_Nspm",
           "dump_conductance_m3_per_s_Pa", "piston_mass_kg", "return_pressure_Pa"}
SUBSTEP_SAFETY = 0.5      # of RK4's ~2.6 / |lambda| (nonlinear valve / clipping margin)
RK4_LIMIT = 2.6           # |lambda h| inside RK4's stability region on both axes


def defaults():
    from nposts_sim.paths import config_file, load_yaml
    return load_yaml(config_file("hydraulics.yaml"))


def _group(r, key, base):
    """Read mapping `key` of reader r with the keys (and defaults) of base -> dict."""
    g = r.mapping(key, {})
    out = {}
    for k, v0 in base.items():
        if k == "valve_order":
            out[k] = g.integer(k, int(v0), lo=1, hi=2)
        elif k == "relief_factor":
            out[k] = g.number(k, float(v0), lo=1.0, hi=2.0)
        elif k == "pressure_loss_fraction":
            out[k] = g.number(k, float(v0), positive=True, hi=1.0)
        elif k in _NONNEG:
            out[k] = g.number(k, float(v0), nonneg=True)
        else:
            out[k] = g.number(k, float(v0), positive=True)
    g.done()
    return out


def parse_hydraulics(data, prescribed, source=None):
    """Validated hydraulics spec: station dict and one merged parameter dict per actuator."""
    base = defaults()
    r = Reader(data, "hydraulics", source)
    station = _group(r, "station", base["station"])
    if station["return_pressure_Pa"] >= station["supply_pressure_Pa"]:
        r.fail("station.return_pressure_Pa", "must be below the supply pressure")
    common = {}
    for grp in GROUPS:
        common[grp] = _group(r, grp, base[grp])
    _check_actuator(r, {k: v for grp in GROUPS for k, v in common[grp].items()})
    driven = {p["body"]: p for p in prescribed}
    acts = []
    seen = set()
    for a in r.items("actuators"):
        name = a.string("body")
        if name not in driven:
            a.fail("body", f"{name!r} is not a prescribed body (hydraulic actuators drive "
                           f"prescribed bodies: {', '.join(driven) or 'none'})")
        if driven[name]["type"] != "external":
            a.fail("body", f"prescribed body {name!r} has motion type "
                           f"{driven[name]['type']!r}; a hydraulic post needs motion: external")
        if name in seen:
            a.fail("body", f"body {name!r} has two hydraulic actuators")
        seen.add(name)
        par = {"body": name}
        for grp in GROUPS:
            par.update(_group(a, grp, common[grp]))
        _check_actuator(a, par)
        acts.append(par)
        a.done()
    if not acts:
        r.fail("actuators", "a hydraulics section needs at least one actuator")
    r.done()
    return {"station": station, "actuators": acts}


def _check_actuator(r, p):
    if p["cushion_start_m"] >= p["half_stroke_m"]:
        r.fail("actuator.cushion_start_m", f"must be inside the half stroke "
                                           f"({p['half_stroke_m']:g} m)")
    if p["displacement_limit_m"] >= p["half_stroke_m"]:
        r.fail("interlocks.displacement_limit_m",
               f"must be inside the half stroke ({p['half_stroke_m']:g} m)")


def kv_of(p):
    """Orifice coefficient: rated flow at half the rated total drop across each land."""
    return p["rated_flow_m3ps"] / math.sqrt(0.5 * p["rated_pressure_drop_Pa"])


def actuator_row(p, station, post_mass, g_axis):
    row = np.zeros(H.NHP)
    A = p["piston_area_m2"]
    v0 = p["dead_volume_m3"] + A * p["half_stroke_m"]
    wv = 2.0 * math.pi * p["valve_frequency_Hz"]
    vals = {
        H.HP_A: A, H.HP_VA0: v0, H.HP_VB0: v0, H.HP_BETA: p["bulk_modulus_Pa"], H.HP_KV: kv_of(p),
        H.HP_CL: p["leakage_m3_per_s_Pa"], H.HP_CVIS: p["seal_damping_Nspm"],
        H.HP_MASS: post_mass + p["piston_mass_kg"], H.HP_MPIST: p["piston_mass_kg"],
        H.HP_SCUSH: p["cushion_start_m"], H.HP_KCUSH: p["cushion_stiffness_Npm"],
        H.HP_CCUSH: p["cushion_damping_Nspm"], H.HP_WV: wv, H.HP_ZV: p["valve_damping"],
        H.HP_ORDER: float(p["valve_order"]), H.HP_KP: p["kp_per_m"], H.HP_KI: p["ki_per_m_s"],
        H.HP_KD: p["kd_s_per_m"], H.HP_TD: p["derivative_filter_s"], H.HP_KFF: p["kff_s_per_m"],
        H.HP_KDP: p["kdp_per_Pa"], H.HP_TDP: p["dp_highpass_s"],
        H.HP_SLIM: p["displacement_limit_m"], H.HP_ELIM: p["error_limit_m"],
        H.HP_GDUMP: p["dump_conductance_m3_per_s_Pa"], H.HP_DPT: p["laminar_pressure_drop_Pa"],
        H.HP_PMAX: p["relief_factor"] * station["supply_pressure_Pa"], H.HP_GAX: g_axis,
        H.HP_ILIM: p["integrator_limit"]}
    for k, v in vals.items():
        row[k] = v
    return row


def oil_column_hz(row, s=0.0, extra_mass=0.0):
    """f = 1/(2 pi) sqrt(beta A^2 (1/Va + 1/Vb) / m) at displacement s, m = piston + platen
    (+ extra_mass rigidly carried)."""
    A, beta = row[H.HP_A], row[H.HP_BETA]
    va, vb = row[H.HP_VA0] + A * s, row[H.HP_VB0] - A * s
    k = beta * A * A * (1.0 / va + 1.0 / vb)
    return math.sqrt(k / (row[H.HP_MASS] + extra_mass)) / (2.0 * math.pi), k


def substep_limit(row, half_stroke):
    """Largest stable RK4 substep (s) of one actuator and the term that sets it.

    Rates (1/s) at their worst over the stroke: oil column + cushion at the stroke end,
    pressure relaxation through the valve's laminar region (+ leakage, dump) in the smallest
    chamber, the valve's natural frequency, the derivative / delta-P filter rates."""
    A, beta, M = row[H.HP_A], row[H.HP_BETA], row[H.HP_MASS]
    # worst end: half way into the cushion (the stiff cushion keeps the piston well off the
    # geometric end, where only the dead volume is left)
    s_end = 0.5 * (row[H.HP_SCUSH] + half_stroke)
    vmin = row[H.HP_VA0] - A * s_end
    w_oil2 = beta * A * A * (1.0 / vmin + 1.0 / (row[H.HP_VB0] + A * s_end)) / M
    w_cush2 = row[H.HP_KCUSH] / M
    g_cush = (row[H.HP_CCUSH] + row[H.HP_CVIS]) / M
    w_mech = math.sqrt(w_oil2 + w_cush2) + g_cush
    slope = row[H.HP_KV] / math.sqrt(row[H.HP_DPT]) + row[H.HP_CL] + row[H.HP_GDUMP]
    lam_p = beta / vmin * slope
    terms = {"oil column + end cushion": w_mech, "pressure relaxation through the valve": lam_p,
             "servo valve": row[H.HP_WV] * (1.0 + row[H.HP_ZV] if row[H.HP_ORDER] == 2 else 1.0),
             "derivative filter": 1.0 / row[H.HP_TD] if row[H.HP_KD] > 0 else 0.0,
             "delta-P high-pass": 1.0 / row[H.HP_TDP] if row[H.HP_TDP] > 0 else 0.0}
    name = max(terms, key=terms.get)
    return SUBSTEP_SAFETY * RK4_LIMIT / terms[name], name, terms


def build_hydraulics(spec, index, pr_names, pr_axis, mass, gravity):
    """(HydModel, HydState, info). index: body name -> index; pr_names: prescribed bodies."""
    hyd = spec["hydraulics"]
    station = hyd["station"]
    acts = hyd["actuators"]
    nh = len(acts)
    npr = len(pr_names)
    pr = np.array([pr_names.index(a["body"]) for a in acts], dtype=np.int64)
    body = np.array([index[a["body"]] for a in acts], dtype=np.int64)
    g = np.asarray(gravity, float)
    rows = np.array([actuator_row(a, station, float(mass[body[i]]), float(g @ pr_axis[pr[i]]))
                     for i, a in enumerate(acts)]).reshape(nh, H.NHP)
    sp = np.zeros(H.NSP)
    sp[H.SP_PS] = station["supply_pressure_Pa"]
    sp[H.SP_PR] = station["return_pressure_Pa"]
    sp[H.SP_TAU] = station["supply_time_constant_s"]
    sp[H.SP_PLOSS] = station["pressure_loss_fraction"] * station["supply_pressure_Pa"]
    sp[H.SP_NSUB] = 1
    is_hyd = np.zeros(npr, dtype=np.int64)
    is_hyd[pr] = 1
    hm = H.HydModel(pr=pr, body=body, p=rows, sp=sp, is_hyd=is_hyd)
    hs = H.HydState(y=np.zeros((nh, H.NY)), y0=np.zeros((nh, H.NY)), out=np.zeros((nh, H.NO)),
                    f0=np.zeros(nh), st=np.zeros(H.NST), st0=np.zeros(H.NST),
                    mot=np.zeros((2, npr, 3)), k=np.zeros((4, H.NY)))
    # a running station at mid-stroke: null-valve pressures half way, supply on
    ps, prr = sp[H.SP_PS], sp[H.SP_PR]
    hs.y[:, H.Y_PA] = hs.y[:, H.Y_PB] = 0.5 * (ps + prr)
    hs.st[H.ST_PS] = hs.st[H.ST_PS_CMD] = ps
    hs.st[H.ST_MODE] = H.RUNNING
    hs.st[H.ST_TRIP_POST] = -1
    lims = [substep_limit(rows[i], acts[i]["half_stroke_m"]) for i in range(nh)]
    i_min = int(np.argmin([l[0] for l in lims]))
    h_max, term, _ = lims[i_min]
    f0, k0 = oil_column_hz(rows[0])
    info = {"substep_max_s": h_max, "substep_term": f"{acts[i_min]['body']}: {term}",
            "oil_column_hz": f0, "oil_column_stiffness_Npm": k0,
            "moving_mass_kg": rows[:, H.HP_MASS].copy(), "names": [a["body"] for a in acts],
            "ramp_s": station["ramp_s"], "station": station}
    return hm, hs, info


def hydraulic_inverse_mass(spec, index, mass):
    """{body index: 1 / (post mass + piston mass)} of the hydraulic posts (they move along
    their axis with that mass: the main step sees it through the elements they touch)."""
    if not spec.get("hydraulics"):
        return {}
    return {index[a["body"]]: 1.0 / (float(mass[index[a["body"]]]) + a["piston_mass_kg"])
            for a in spec["hydraulics"]["actuators"]}
