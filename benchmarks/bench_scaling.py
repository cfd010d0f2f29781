"""How cost grows with work: bodies (1 to 8 vehicles side by side, wheels bolted so contact
does not dominate), contact points per wheel (10^2 to 10^5 on the default rig scene),
simulated duration, and the matrix on 1 and 2 workers.

    ./nposts.sh python benchmarks/bench_scaling.py [--only bodies,points,duration,matrix]
Sections not run keep their figures from the last saved results/bench_scaling.json.
"""
import argparse
import copy
import json
import tempfile
import time

import numpy as np

from _util import OUT, save, step_cost_us


def _layout(scene="rig_default"):
    """The rig layout of a scene (posts, sample rate): rig/files.py."""
    from nposts_sim.rig.files import layout_of_scene
    return layout_of_scene(scene)

# (points around, points across) per wheel: 72 .. 98 304 points
POINT_GRIDS = ((36, 2), (72, 3), (96, 6), (192, 12), (384, 24), (768, 48), (1536, 64))


def points_per_wheel(res):
    """Cost per step of the default rig scene against the contact points per wheel, timed
    after 0.3 s of the vehicle dropping onto its pans (the scene starts with the wheels one
    static deflection above the pans), so every wheel is in contact; the contact pass's
    counters give the points in contact."""
    from nposts_sim.scene import load_scene
    from nposts_sim.simulator import Simulator
    print("cost per step against contact points per wheel (default rig scene, posts held)")
    for n_around, n_across in POINT_GRIDS:
        spec = load_scene({"name": "pts", "rig": {"variant": "contact",
                                                  "contact_points_around": n_around,
                                                  "contact_points_across": n_across}})
        t0 = time.perf_counter()
        n_posts = _layout(spec).n_posts
        sim = Simulator(spec, external_drive=lambda t: np.zeros((len(t), n_posts, 3)))
        build = time.perf_counter() - t0
        sim.run(0.3, output_rate=10.0)
        n_steps = max(50, int(2e5 // (n_around * n_across)))
        us, _ = step_cost_us(sim, n_steps, repeats=3)
        contacts = int(np.sum(sim.cs.pair_contacts))
        npts = n_around * n_across
        res["points"].append({"points_per_wheel": npts, "us_per_step": us, "build_s": build,
                              "contacts": contacts, "rtf": sim.dt / (us * 1e-6)})
        print(f"  {npts:6d} points/wheel: {us:9.1f} us/step (RTF {sim.dt / (us * 1e-6):6.2f}), "
              f"{contacts:5d} points in contact, build {build:.1f} s")


def vehicles(n):
    """n copies of the bolted rig scene, 6 m apart in y."""
    from nposts_sim.rig.vehicle import expand_rig
    one = expand_rig({"variant": "bolted"})
    out = {"name": f"{n}_vehicles", "bodies": [], "joints": [], "elements": [], "prescribed": [],
           "solver": one["solver"]}
    for k in range(n):
        s = copy.deepcopy(one)
        ren = {b["name"]: f"v{k}_{b['name']}" for b in s["bodies"]}
        dy = 6.0 * k
        for b in s["bodies"]:
            b["name"] = ren[b["name"]]
            b["position"] = [b["position"][0], b["position"][1] + dy, b["position"][2]]
        for j in s["joints"]:
            j["name"] = f"v{k}_{j['name']}"
            j["body1"], j["body2"] = ren[j["body1"]], ren[j["body2"]]
            j["point"] = [j["point"][0], j["point"][1] + dy, j["point"][2]]
        for e in s["elements"]:
            e["name"] = f"v{k}_{e['name']}"
            e["body1"], e["body2"] = ren[e["body1"]], ren[e["body2"]]
        for p in s["prescribed"]:
            p["body"] = ren[p["body"]]
        for key in ("bodies", "joints", "elements", "prescribed"):
            out[key] += s[key]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="bodies,points,duration,matrix")
    only = set(ap.parse_args().only.split(","))
    old = OUT / "bench_scaling.json"
    res = json.loads(old.read_text()) if old.exists() else {}
    for key in only:
        res[key] = {} if key == "matrix" else []
    if "bodies" in only:
        bodies(res)
    if "points" in only:
        points_per_wheel(res)
    if "duration" in only:
        duration(res)
    if "matrix" in only:
        matrix(res)
    save("bench_scaling", res)


def bodies(res):
    from nposts_sim.simulator import Simulator
    print("cost per step against the number of bodies (bolted vehicles, no contact)")
    n_steps = 5000
    for n in (1, 2, 4, 8):
        sim = Simulator(vehicles(n), external_drive=lambda t, n=n: np.zeros((len(t), _layout("rig_bolted").n_posts * n, 3)))
        m = sim.model
        us, _ = step_cost_us(sim, n_steps, repeats=5)
        res["bodies"].append({"vehicles": n, "bodies": len(m.mass), "us_per_step": us,
                              "us_per_body_step": us / len(m.mass)})
        print(f"  {n} vehicle(s), {len(m.mass):4d} bodies: {us:7.2f} us/step, "
              f"{us / len(m.mass) * 1e3:6.1f} ns per body-step")


def duration(res):
    from nposts_sim.simulator import Simulator
    print("cost per step against simulated duration (1 bolted vehicle)")
    lay = _layout("rig_bolted")
    sim = Simulator("rig_bolted", external_drive=lambda t: np.zeros((len(t), lay.n_posts, 3)))
    for dur in (1.0, 10.0, 60.0):
        t0 = time.perf_counter()
        r = sim.run(dur, output_rate=lay.sample_rate_hz)
        w = time.perf_counter() - t0
        res["duration"].append({"sim_s": dur, "us_per_step": w / r.steps * 1e6, "rtf": dur / w})
        print(f"  {dur:5.0f} s simulated: {w / r.steps * 1e6:6.2f} us/step (RTF {dur / w:.1f}), "
              "recording included")


def matrix(res):
    print("the matrix's four 15 s shake_70mm runs on 1 and 2 workers (default scene)")
    from nposts_sim.rig.excitations import matrix_runs
    from nposts_sim.rig.matrix import run_matrix
    runs = [r for r in matrix_runs() if r.name.startswith("shake_70mm_1.")][:4]
    for w in (1, 2):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            run_matrix(None, runs, d, workers=w, plot=False)
            wall = time.perf_counter() - t0
        res["matrix"][w] = wall
        print(f"  {len(runs)} runs on {w} worker(s): {wall:.1f} s wall")
    print(f"  speed-up on 2 workers: {res['matrix'][1] / res['matrix'][2]:.2f}x")


if __name__ == "__main__":
    main()
