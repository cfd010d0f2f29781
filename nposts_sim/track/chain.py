"""The `track_chain:` scene expansion: N rigid shoes in a row along x, joined by revolute
penalty pins about y, each a contact master (a grid of points on its ground face) on a rigid
terrain (track/terrain.py), under gravity. Data: config/track.yaml (or `file:`), each value
overridable in the section. docs/track.md.

Shoe i (0-based) is a box pitch x width x thickness centred at x = start + i pitch; the chain
starts straight and level, every ground face `clearance` above the highest terrain under the
chain (dropped flat); pin i joins shoe i and i+1 at
x = start + (i + 1/2) pitch on the shoes' mid-plane. The world is the terrain's body
(`ground`, fixed).
"""
from pathlib import Path

from nposts_sim.paths import config_dir, load_yaml
from nposts_sim.scene.checks import Reader

from .terrain import max_height, terrain_profile

G = 9.81   # m/s^2, the gravity of the expanded scene (the tests' hand values use it)


def track_data(path=None):
    """config/track.yaml (or `path`) as a dict."""
    return load_yaml(Path(path) if path else config_dir() / "track.yaml")


def shoe_names(n):
    return [f"shoe{i + 1}" for i in range(n)]


def expand_track_chain(section, source=None):
    """`track_chain:` options -> scene dict (bodies, joints, contact, effects, solver)."""
    r = Reader(section, "track_chain", source)
    data = track_data(r.string("file", None) or None)
    sh, pin, gc = data["shoe"], data["pin"], data["ground_contact"]
    n = r.integer("shoes", 20, lo=2, hi=1000)
    mass = r.number("shoe_mass", float(sh["mass_kg"]), positive=True)
    pitch = r.number("pitch", float(sh["pitch_m"]), positive=True)
    width = r.number("width", float(sh["width_m"]), positive=True)
    thick = r.number("thickness", float(sh["thickness_m"]), positive=True)
    k_pin = r.number("pin_stiffness", float(pin["stiffness_N_per_m"]), positive=True)
    span = r.number("pin_span", float(pin["span_m"]), positive=True)
    nx = r.integer("points_along", int(gc["points_along"]), lo=1, hi=100)
    ny = r.integer("points_across", int(gc["points_across"]), lo=1, hi=100)
    start = r.number("start", 0.0)
    clearance = r.number("clearance", 0.02, nonneg=True)
    friction = r.boolean("friction", True)
    tr = Reader(r.raw("terrain", {}), r.sub("terrain"), source)
    tx, tz = terrain_profile(tr)
    t_width = tr.number("width", 2.0 * width, positive=True)
    tr.done()
    r.done()
    if start - 0.5 * pitch < tx[0] or start + (n - 0.5) * pitch > tx[-1]:
        r.fail("shoes", f"the chain spans x = {start - 0.5 * pitch:g} .. {start + (n - 0.5) * pitch:g} m, "
                        f"beyond the terrain ({tx[0]:g} .. {tx[-1]:g} m)")
    inertia = [mass / 12.0 * (width ** 2 + thick ** 2), mass / 12.0 * (pitch ** 2 + thick ** 2),
               mass / 12.0 * (pitch ** 2 + width ** 2)]
    names = shoe_names(n)
    bodies = [{"name": "ground", "fixed": True}]
    masters, pairs = [], []
    # dropped flat: every ground face `clearance` above the highest terrain under the chain
    z = max_height(tx, tz, start - 0.5 * pitch, start + (n - 0.5) * pitch) + clearance + 0.5 * thick
    for i, name in enumerate(names):
        x = start + i * pitch
        bodies.append({"name": name, "mass": mass, "inertia": inertia, "position": [x, 0.0, z]})
        masters.append({"name": name, "body": name,
                        "patch": {"size_x": pitch, "size_y": width, "points_x": nx, "points_y": ny,
                                  "z": -0.5 * thick}})
        pairs.append({"master": name, "slave": "terrain"})
    joints = [{"name": f"pin{i + 1}", "type": "revolute", "body1": names[i], "body2": names[i + 1],
               "point": [start + (i + 0.5) * pitch, 0.0, z], "axis": [0, 1, 0],
               "stiffness": k_pin, "span": span} for i in range(n - 1)]
    contact = {
        "masters": masters,
        "slaves": [{"name": "terrain", "body": "ground",
                    "profile": {"x": tx.tolist(), "z": tz.tolist(), "width": t_width}}],
        "pairs": pairs,
        "defaults": {"deflection": float(gc["deflection_m"]), "damping_ratio": float(gc["damping_ratio"]),
                     "friction_coefficient": float(gc["friction_coefficient"]), "stick": float(gc["stick_m"]),
                     "slip_speed": float(gc["slip_speed_mps"]), "load": float(gc["design_load_N"]),
                     "mass": mass}}
    effects = ["gravity", "joints", "contact"] + (["contact_friction"] if friction else [])
    return {"name": "track_chain", "gravity": [0.0, 0.0, -G], "bodies": bodies, "joints": joints,
            "contact": contact, "effects": effects, "solver": {"output_rate": 200.0}}
