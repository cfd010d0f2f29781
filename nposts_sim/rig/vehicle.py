"""The reference vehicle on its rig, written out as an ordinary scene.

A scene file with a `rig:` section is expanded here into bodies, joints, elements, prescribed
motions and a `contact:` section, from config/vehicle.yaml and the rig layout (config/rig.yaml
through rig/layout.py; the data sheet's values, in SI). The result goes through the same
validation as any scene. The expansion registers itself with the scene loader (entry point
group ``nposts_sim.scene_sections`` in setup.py; scene/registry.py): the scene package never
imports the rig. So do the data sheet's contact defaults (``nposts_sim.scene_defaults``).

Frames: world = hull frame at the design position (hull CG at the origin), REP-103.
"""
import numpy as np

from nposts_sim.core.contact import PanGeometry
from nposts_sim.paths import config_file, load_yaml
from nposts_sim.scene.checks import Reader
from nposts_sim.scene.parse import STANDARD_GRAVITY

from .arms import arm_parts, read_road_arms
from .files import read_rig_files, spec_files
from .layout import rig_layout
from .strut import read_suspension, strut_parts
from .vehicle_file import check_vehicle

VARIANTS = ("contact", "bolted")


def vehicle_data(path=None):
    """The vehicle file (default config/vehicle.yaml) as a dict."""
    return load_yaml(config_file("vehicle.yaml") if path is None else path)


def scene_vehicle(spec):
    """The vehicle data of a loaded scene (its `rig: {vehicle: ...}`, else the default)."""
    return vehicle_data(spec_files(spec).vehicle)


def unsprung_masses(veh, layout):
    """(n_posts,) kg: each wheel's unsprung mass, its wheel and its road arm (trailing arm) or
    its carrier (strut, rig/strut.py)."""
    sus = read_suspension(veh.get("suspension"), layout.stations_per_side)
    arm = veh["road_arm"]["mass_kg"] if any(s is None for s in sus) else 0.0
    return np.array([veh["road_wheel"]["mass_kg"] + (arm if sus[k] is None else
                                                     sus[k]["carrier"]["mass"])
                     for k in layout.station], dtype=float)


def static_wheel_load(veh=None, layout=None):
    """Static load per wheel (N): the vehicle's weight (hull, arms or carriers, wheels)
    shared by its wheels (one per post of the rig layout): the mean wheel load."""
    veh = vehicle_data() if veh is None else veh
    lay = rig_layout() if layout is None else layout
    n = lay.n_posts
    if "suspension" not in veh:       # every station a trailing arm
        total = veh["hull"]["mass_kg"] + n * (veh["road_arm"]["mass_kg"]
                                              + veh["road_wheel"]["mass_kg"])
    else:
        total = veh["hull"]["mass_kg"] + float(unsprung_masses(veh, lay).sum())
    return float(total) * STANDARD_GRAVITY / n


def data_sheet_contact(veh=None, layout=None):
    """The data sheet's wheel-pan contact from config/vehicle.yaml (`contact`, the wheel's
    width, the static wheel load, arm + wheel mass) and the rig layout (wheel radius): the
    keyword arguments of core.contact.wheel_pan_parameters, SI."""
    veh = vehicle_data() if veh is None else veh
    layout = rig_layout() if layout is None else layout
    c = veh["contact"]
    return {"n_circ": int(c["n_circ"]), "n_width": int(c["n_width"]),
            "radius": float(layout.wheel_radius_m), "width": float(veh["road_wheel"]["width_m"]),
            "load": static_wheel_load(veh, layout), "deflection": float(c["deflection_m"]),
            "zeta": float(c["damping_ratio"]),
            "mass": float(veh["road_arm"]["mass_kg"] + veh["road_wheel"]["mass_kg"])
            if "suspension" not in veh else float(unsprung_masses(veh, layout).mean()),
            "s_p": float(c["separation_damping"]), "mu": float(c["friction_coefficient"]),
            "stick": float(c["stick_m"])}


def data_sheet_pan(layout=None):
    """PanGeometry of the rig's dishpans (config/rig.yaml `pans`, through the rig layout)."""
    return PanGeometry(**(rig_layout() if layout is None else layout).pan)


def contact_defaults():
    """The `contact:` section's defaults (registered with the scene loader, setup.py entry
    point ``nposts_sim.scene_defaults: contact``): the data sheet's pair parameters (keys of
    data_sheet_contact), its dishpan (PanGeometry) and the slip speed (m/s)."""
    veh, layout = vehicle_data(), rig_layout()
    return {"pair": data_sheet_contact(veh, layout), "pan": data_sheet_pan(layout),
            "slip_speed": float(veh["contact"]["slip_speed_mps"])}


def _arm_frame(theta):
    d = np.array([-np.cos(theta), 0.0, -np.sin(theta)])   # pivot -> axle, trailing and down
    y = np.array([0.0, 1.0, 0.0])
    return d, np.column_stack([d, y, np.cross(d, y)])


def expand_rig(section, source=None):
    """`rig:` options -> scene dict (bodies, joints, elements, prescribed, contact); the rig
    and the vehicle are the files `layout:` and `vehicle:` name (rig/files.py)."""
    r = Reader(section, "rig", source)
    files = read_rig_files(r)
    variant = r.string("variant", "contact", choices=VARIANTS)
    pans = r.string("pans", "data_sheet", choices=("data_sheet", "flat"))
    harness = r.boolean("harness", False)
    veh, lay = vehicle_data(files.vehicle), rig_layout(files.layout)
    n_posts = lay.n_posts
    suspension = check_vehicle(veh, n_posts, str(files.vehicle))
    jk = r.number("joint_stiffness", float(veh["joints"]["stiffness_N_per_m"]), positive=True)
    damping_mode = r.string("damping_mode", "implicit", choices=("explicit", "implicit"))
    c = veh["contact"]
    n_circ = r.integer("contact_points_around", int(c["n_circ"]), lo=8, hi=100000)
    n_width = r.integer("contact_points_across", int(c["n_width"]), lo=1, hi=1000)
    arc = r.number("contact_arc_deg", float(c["lower_arc_deg"]), positive=True, hi=360.0)
    tread = r.string("contact_tread", str(c["tread"]), choices=("strips", "points"))
    search = r.string("contact_search", "tree", choices=("tree", "brute_force"))
    kp_scale = r.number("contact_stiffness_scale", 1.0, positive=True)
    spread = r.boolean("stiffness_spread", True)
    lab = r.mapping("lab_twin", None)
    wheels = r.mapping("wheels", None)
    posts = r.string("posts", "ideal", choices=("ideal", "hydraulic"))
    # selective inertia scaling of arms and wheels about the axes perpendicular to their
    # revolute axis (y); 1 = the data sheet's inertias (docs/scene-format.md, bodies[])
    scaling = r.number("inertia_scaling", 1.0, lo=1.0)
    arm_model = read_road_arms(r.mapping("road_arms", None), veh)   # rig/arms.py
    tb = veh.get("torsion_bar")       # trailing arms only (rig/strut.py: the strut's own)
    r.done()
    lab_k = lab_c = None
    if lab is not None:
        lab_k = lab.array("stiffness_factor", (n_posts,))
        lab_c = lab.array("damping_factor", (n_posts,))
        lab.done()
    per_wheel = wheel_overrides(wheels, lay)

    th0 = lay.rest_angle_rad
    L = lay.arm_length_m
    d, R_arm = _arm_frame(th0)
    deflection = float(c["deflection_m"])
    bodies = [{"name": "hull", "mass": veh["hull"]["mass_kg"],
               "inertia": veh["hull"]["inertia_kgm2"], "position": [0.0, 0.0, 0.0]}]
    joints, elements, prescribed = [], [], []
    masters, slaves, pairs = [], [], []
    tb_angle = np.radians(tb["angle_deg"]).tolist() if tb else None
    pan_geom = data_sheet_pan(lay)._asdict()
    contact = data_sheet_contact(veh, lay)
    for i, name in enumerate(lay.post_order):
        pivot = np.array([lay.pivot_x[i], lay.pivot_y[i], lay.pivot_z])
        axle = pivot + L * d
        wheel_name, post_name = f"wheel_{name}", f"post_{name}"
        strut = suspension[lay.station[i]]
        if strut is not None:       # rig/strut.py: carrier on a prismatic, linear spring
            sb, sj, se = strut_parts(name, strut, axle, veh["road_wheel"], veh["joints"],
                                     per_wheel["stiffness_factor"][i],
                                     per_wheel["damping_factor"][i])
        else:
            sb, sj, se = _arm_station(i, name, arm_model, veh, pivot, axle, d, R_arm, L, th0,
                                      jk, scaling, spread, lab_k, lab_c, per_wheel,
                                      damping_mode, tb_angle)
        bodies += sb
        pan_top = lay.pan_z - (deflection if variant == "contact" else 0.0)
        # the pan (and its post) sit pan_offset behind the wheel: the wheel stands
        # pan_offset_m forward (+x) of its pan's centre
        post_pos = [float(lay.pan_x[i]) - float(per_wheel["pan_offset_m"][i]), float(lay.pan_y[i]),
                    pan_top]
        bodies.append({"name": post_name, "mass": veh["post"]["mass_kg"],
                       "inertia": [1.0, 1.0, 1.0], "position": post_pos})
        joints += sj
        elements += se
        prescribed.append({"body": post_name, "axis": [0, 0, 1], "motion": {"type": "external"}})
        if variant == "bolted":
            # wheel centre held on a line along x through the post: the wheel may roll (x),
            # as it does on a pan, but follows the post in y and z
            joints.append({"name": f"bolt_{name}", "type": "point_on_line", "body1": post_name,
                           "body2": wheel_name, "point": axle.tolist(), "axis": [1, 0, 0],
                           "stiffness": jk})
        else:
            kind = lay.pan_kind[i] if pans == "data_sheet" else "flat"
            masters.append({"name": wheel_name, "body": wheel_name,
                            "wheel": {"radius": contact["radius"], "width": contact["width"],
                                      "points_around": n_circ, "points_across": n_width,
                                      "lower_arc_deg": arc, "tread": tread}})
            slaves.append({"name": f"pan_{name}", "body": post_name, "dishpan": kind,
                           "pan": pan_geom})
            pairs.append({"master": wheel_name, "slave": f"pan_{name}"})
    if harness:
        h = veh["harness"]
        roof = [0.0, 0.0, h["roof_z_m"]]
        ceiling = [0.0, 0.0, h["roof_z_m"] + 1.0]
        bodies.append({"name": "lab_ceiling", "fixed": True, "position": ceiling})
        elements.append({"name": "harness", "type": "truss", "body1": "hull", "point1": roof,
                         "body2": "lab_ceiling", "point2": ceiling,
                         "stiffness": h["stiffness_N_per_m"], "length": 1.0 + h["slack_m"],
                         "tension_only": True})
    scene = {"bodies": bodies, "joints": joints, "elements": elements, "prescribed": prescribed,
             # energy check on: with the contact friction's slip work counted (docs/contact.md
             # section 5) the balance holds to 1.2e-3 on the stop-reaching shake 70 mm 1.5 Hz
             # and 4.5e-4 on the 90 mm ramp (before: drifts of tens of percent); the bound is
             # the solver's default 0.05, 40x that. Runaway speed / spin / non-finite state
             # stop a truly unstable run within a few steps
             "solver": {"output_rate": float(lay.sample_rate_hz), "energy_bound": 0.05,
                        "max_speed": 20.0, "max_spin": 500.0}}
    if posts == "hydraulic":
        # servo-hydraulic posts, every value from config/hydraulics.yaml (scene/hydraulics.py)
        scene["hydraulics"] = {"actuators": hydraulic_actuators(lay)}
    if masters:
        scene["contact"] = {
            "search": search, "masters": masters, "slaves": slaves,
            "pairs": pairs, "defaults": {
                "deflection": deflection, "damping_ratio": contact["zeta"],
                "separation_damping": contact["s_p"],
                "friction_coefficient": contact["mu"], "stick": contact["stick"],
                "load": contact["load"], "mass": contact["mass"],
                "slip_speed": c["slip_speed_mps"], "stiffness_scale": kp_scale}}
    return scene


def _arm_station(i, name, arm_model, veh, pivot, axle, d, R_arm, L, th0, jk, scaling, spread,
                 lab_k, lab_c, per_wheel, damping_mode, tb_angle):
    """Bodies (arm parts, wheel), joints (pivot, axle) and elements (torsion bar, arm beams)
    of trailing-arm station ``name`` (post index i)."""
    tb, dm, fr, sp = (veh[k] for k in ("torsion_bar", "damping", "friction", "stops"))
    arm_name, wheel_name = f"road_arm_{name}", f"wheel_{name}"
    bodies, joints, elements = [], [], []
    arm_bodies, arm_elements, arm_first, arm_last = arm_parts(
        arm_name, arm_model, veh["road_arm"], pivot, d, R_arm, L)
    bodies += arm_bodies
    bodies.append({"name": wheel_name, "mass": veh["road_wheel"]["mass_kg"],
                   "inertia": veh["road_wheel"]["inertia_kgm2"], "position": axle.tolist()})
    if scaling != 1.0:
        for b in bodies[-1 - len(arm_bodies):]:
            b["inertia_scaling"] = {"axis": [0.0, 1.0, 0.0], "factor": scaling}
    joints.append({"name": f"pivot_{name}", "type": "revolute", "body1": "hull",
                   "body2": arm_first, "point": pivot.tolist(), "axis": [0, 1, 0],
                   "stiffness": jk, "span": veh["joints"]["span_m"]})
    joints.append({"name": f"axle_{name}", "type": "revolute", "body1": arm_last,
                   "body2": wheel_name, "point": axle.tolist(), "axis": [0, 1, 0],
                   "stiffness": jk, "span": veh["joints"]["span_m"]})
    kf = tb["stiffness_factor"][i] if spread else 1.0
    cf = 1.0
    if lab_k is not None:
        kf *= lab_k[i]
        cf = lab_c[i]
    kf *= per_wheel["stiffness_factor"][i]
    cf *= per_wheel["damping_factor"][i]
    fm = fr["moment_Nm"] if per_wheel["friction_moment_Nm"] is None \
        else float(per_wheel["friction_moment_Nm"][i])
    elements.append({
        "name": arm_name, "type": "rotational_spring", "body1": "hull", "body2": arm_first,
        "axis": [0, -1, 0], "angle": th0, "reference": d.tolist(),
        "torque": {"angle": tb_angle, "torque": [t * kf for t in tb["torque_Nm"]]},
        "damping": {"rate": dm["rate_radps"], "moment": [mm * cf for mm in dm["moment_Nm"]]},
        "damping_mode": damping_mode,
        "friction": {"moment": fm, "stiffness": fm / fr["stick_rad"],
                     "slip_rate": fr["slip_rate_radps"]},
        "stops": {"lower": np.radians(sp["jounce_deg"]), "upper": np.radians(sp["rebound_deg"]),
                  "stiffness": sp["stiffness_Nm_per_rad"], "damping": sp["damping_Nms_per_rad"]}})
    elements += arm_elements
    return bodies, joints, elements


WHEEL_KEYS = ("stiffness_factor", "damping_factor", "friction_moment_Nm", "pan_offset_m")


def wheel_overrides(reader, layout=None):
    """`rig: {wheels: {...}}`: per-wheel (the layout's post order) values of a calibrated
    vehicle, each an optional list of n_posts: stiffness_factor and damping_factor multiply the torsion bar's
    torque and damping curves (on top of the data sheet's spread and any lab_twin factors),
    friction_moment_Nm replaces the data sheet's friction moment (the stick stiffness follows:
    same stick angle), pan_offset_m is the wheel's fore-aft position in its dishpan (m, +x
    forward of the pan's centre). Missing keys: the data sheet's values (factors 1, offset 0)."""
    lay = rig_layout() if layout is None else layout
    n = lay.n_posts
    out = {"stiffness_factor": np.ones(n), "damping_factor": np.ones(n),
           "friction_moment_Nm": None, "pan_offset_m": np.zeros(n)}
    if reader is None:
        return out
    which = f"{n} values, {lay.post_order[0]}..{lay.post_order[-1]}"
    for key in WHEEL_KEYS:
        v = reader.array(key, (n,), default=None)
        if v is None:
            continue
        if key != "pan_offset_m" and not np.all(v > 0):
            reader.fail(key, f"must be positive ({which})")
        if key == "pan_offset_m" and not np.all(np.abs(v) < 0.2):
            reader.fail(key, f"must lie within +-0.2 m of the pan's centre ({which})")
        out[key] = v
    reader.done()
    return out


def post_names(layout=None):
    """The posts' joint names of ``layout`` (default the default rig's): post_L1 ..."""
    return list((rig_layout() if layout is None else layout).post_joints)


def arm_names(layout=None):
    """The road arms' joint names of ``layout`` (default the default rig's): road_arm_L1 ..."""
    return list((rig_layout() if layout is None else layout).arm_joints)


SIZED_KEYS = (("actuator", "half_stroke_m"), ("actuator", "cushion_start_m"),
              ("interlocks", "displacement_limit_m"))   # follow a post's stroke (hydraulics.yaml)


def hydraulic_actuators(lay) -> list:
    """The `hydraulics.actuators` entries, one per post, post order. A post whose stroke
    differs from the one config/hydraulics.yaml's actuator is sized for (``sized_for_stroke_m``)
    gets that file's half stroke, end-cushion start and displacement interlock moved by the
    difference: the same margins beyond its envelope. Posts of that stroke take the file's."""
    from nposts_sim.scene.hydraulics import defaults
    d = defaults()
    s0 = float(d["sized_for_stroke_m"])
    out = []
    for name, stroke in zip(lay.post_joints, lay.envelope.stroke_m.tolist()):
        a = {"body": name}
        if stroke != s0:
            for grp, key in SIZED_KEYS:
                a.setdefault(grp, {})[key] = float(d[grp][key]) + (stroke - s0)
        out.append(a)
    return out
