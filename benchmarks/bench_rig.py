"""The rig's figures: real-time factor of the default scene at its default accuracy (one
core, JIT excluded), offline replay speed of a 15 s bag, contact search cost (tree vs brute
force) as points and polygons grow, and optionally the 38-run matrix wall time.

    ./nposts.sh python benchmarks/bench_rig.py [--matrix]
"""
import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from _util import save

REPO = Path(__file__).resolve().parents[1]


def rtf_default(repeats=3):
    from nposts_sim.rig.excitations import run_by_name
    from nposts_sim.rig.runner import simulate
    from nposts_sim.rig.session import RigSession
    out = {}
    for scene in ("rig_default", "rig_bolted"):
        sess = RigSession(scene)
        spec = run_by_name("shake_70mm_1.0hz")
        simulate(sess, spec._replace(duration_s=0.2))           # JIT warm-up
        walls = [simulate(sess, spec).wall_time_s for _ in range(repeats)]
        w = statistics.median(walls)
        steps = int(round(spec.duration_s / sess.dt))
        out[scene] = {"wall_s": w, "rtf": spec.duration_s / w, "us_per_step": w / steps * 1e6,
                      "dt_s": sess.dt, "walls": walls}
        print(f"  {scene:12s} shake_70mm_1.0hz (15 s): median {w:.2f} s wall, RTF {spec.duration_s / w:.2f}, "
              f"{w / steps * 1e6:.1f} us/step at dt {sess.dt:.3g} s")
    return out


def replay_speed():
    from nposts_sim.replay_cli import replay
    bag = REPO / "bags" / "shake_70mm_1.0hz"
    replay(bag, scene="rig_default")                            # warm-up + settle cache
    t0 = time.perf_counter()
    r = replay(bag, scene="rig_default")
    w = time.perf_counter() - t0
    print(f"  offline replay of the 15 s bag: {w:.2f} s wall (RTF {15.0 / w:.2f}, incl. reading, "
          f"comparing; model alone RTF {r.get('rtf', float('nan')):.2f})")
    return {"wall_s": w, "rtf": 15.0 / w, "model_rtf": r.get("rtf")}


def search_scaling():
    from nposts_sim.core.contact import find_contacts, make_contact, plate, wheel_points
    rows = []
    for n_circ, n_width, nx in ((36, 3, 10), (144, 7, 32), (720, 14, 100), (2880, 35, 316),
                                (7200, 140, 1000)):
        pts, area = wheel_points(0.35, 0.22, n_circ, n_width)
        pts = pts + np.array([0.0, 0.0, 0.34])      # wheel pressed 10 mm into the plate
        surf = plate(0.0, 0.0, 0.0, 0.9, 0.4, nx, max(1, nx // 2))
        n_poly = len(surf.polys)
        x = np.zeros((1, 3))
        R = np.eye(3)[None]
        row = {"points": len(pts), "polygons": n_poly}
        for tree in (True, False):
            if not tree and len(pts) * n_poly > 3e7:
                row["brute_us"] = None
                continue
            cm, cs = make_contact([dict(body=-1, points=pts, area=area)],
                                  [dict(body=-1, surface=surf)],
                                  [dict(master=0, slave=0, k_p=1e8, c_p=0.0, s_p=0.2, mu=0.6,
                                        k_a=1e8, v_s=0.5, d_max=0.05, skin=0.0)], use_tree=tree)
            find_contacts(cm, cs, 0, x, R, use_tree=tree)          # warm-up
            reps = max(3, int(2e5 / (len(pts) + n_poly)))
            t0 = time.perf_counter()
            for _ in range(reps):
                c = find_contacts(cm, cs, 0, x, R, use_tree=tree)
            us = (time.perf_counter() - t0) / reps * 1e6
            row["tree_us" if tree else "brute_us"] = us
            row["contacts"] = len(c["point"])
        rows.append(row)
        b = f"{row['brute_us']:10.1f}" if row.get("brute_us") else "   (skipped)"
        print(f"  {row['points']:8d} points x {n_poly:8d} polygons: tree {row['tree_us']:10.1f} us, "
              f"brute force {b} us ({row['contacts']} contacts)")
    return rows


def matrix_wall():
    from nposts_sim.rig.excitations import matrix_runs
    from nposts_sim.rig.matrix import run_matrix
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        rows = run_matrix(None, matrix_runs(), d, workers=2, plot=False)
        w = time.perf_counter() - t0
    print(f"  38-run matrix on 2 workers: {w:.0f} s wall ({sum(r.get('stable', False) for r in rows)} stable)")
    return {"wall_s": w}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--matrix", action="store_true", help="also time the whole 38-run matrix")
    a = ap.parse_args()
    res = {}
    print("default rig scene, one core (targets: RTF >= 20 with contact)")
    res["rtf"] = rtf_default()
    print("offline replay (target: >= 20x real time)")
    res["replay"] = replay_speed()
    print("contact search, one pass over one wheel/plate pair (full search, no candidate list)")
    res["search"] = search_scaling()
    if a.matrix:
        res["matrix"] = matrix_wall()
    save("bench_rig", res)


if __name__ == "__main__":
    main()
