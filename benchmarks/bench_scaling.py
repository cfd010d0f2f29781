"""How cost grows with work: bodies (1 to 8 vehicles side by side, wheels bolted so contact
does not dominate), simulated duration, and the matrix on 1 and 2 workers.

    ./nposts.sh python benchmarks/bench_scaling.py
"""
import copy
import tempfile
import time

import numpy as np

from _util import save, step_cost_us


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
    from nposts_sim.simulator import Simulator
    res = {"bodies": [], "duration": [], "matrix": {}}
    print("cost per step against the number of bodies (bolted vehicles, no contact)")
    n_steps = 5000
    for n in (1, 2, 4, 8):
        sim = Simulator(vehicles(n), external_drive=lambda t, n=n: np.zeros((len(t), 12 * n, 3)))
        m = sim.model
        us, _ = step_cost_us(sim, n_steps, repeats=5)
        res["bodies"].append({"vehicles": n, "bodies": len(m.mass), "us_per_step": us,
                              "us_per_body_step": us / len(m.mass)})
        print(f"  {n} vehicle(s), {len(m.mass):4d} bodies: {us:7.2f} us/step, "
              f"{us / len(m.mass) * 1e3:6.1f} ns per body-step")
    print("cost per step against simulated duration (1 bolted vehicle)")
    sim = Simulator("rig_bolted", external_drive=lambda t: np.zeros((len(t), 12, 3)))
    for dur in (1.0, 10.0, 60.0):
        t0 = time.perf_counter()
        r = sim.run(dur, output_rate=205.0)
        w = time.perf_counter() - t0
        res["duration"].append({"sim_s": dur, "us_per_step": w / r.steps * 1e6, "rtf": dur / w})
        print(f"  {dur:5.0f} s simulated: {w / r.steps * 1e6:6.2f} us/step (RTF {dur / w:.1f}), "
              "recording included")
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
    save("bench_scaling", res)


if __name__ == "__main__":
    main()
