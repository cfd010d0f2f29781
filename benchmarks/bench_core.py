"""Solver-core cost: microseconds per step of the 37-body vehicle on its posts without
contact (hull, 12 arms, 12 wheels, 12 posts, 24 revolute joints, 12 rotational springs), JIT
compile time, and how fast a second process is ready with the kernels cached.

    ./nposts.sh python benchmarks/bench_core.py
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

from _util import save, step_cost_us

READY = """
import time; t0 = time.perf_counter()
import numpy as np
from nposts_sim.simulator import Simulator
sim = Simulator('rig_bolted', external_drive=lambda t: np.zeros((len(t), 12, 3)))
sim.advance(10, np.zeros((11, len(sim.model.pr_body), 3)))
print(time.perf_counter() - t0)
"""


def ready_time(cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", READY], env=env, capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main():
    with tempfile.TemporaryDirectory() as d:
        cold = ready_time(d)       # compiles every kernel
        warm = ready_time(d)       # loads them from the cache
    from nposts_sim.core import model as M
    from nposts_sim.simulator import Simulator
    sim = Simulator("rig_bolted", external_drive=lambda t: np.zeros((len(t), 12, 3)))
    m = sim.model
    n = 20000
    us, ts = step_cost_us(sim, n, repeats=7)
    counts = dict(bodies=len(m.mass), pins=len(m.pin_b1), rotational_springs=len(m.rs_b1),
                  prescribed=len(m.pr_body))
    print("37-body vehicle on its posts, no contact (scene rig_bolted)")
    print(f"  model: {counts}")
    print(f"  dt = {sim.dt:.3g} s (stable estimate {sim.built.dt_limit:.3g} s, set by "
          f"{sim.built.dt_element})")
    print(f"  cost: median {us:.2f} us/step over 7 x {n} steps (min {min(ts):.2f}, "
          f"max {max(ts):.2f}); target <= 3 us/step")
    print(f"  real-time factor at this dt: {sim.dt / (us * 1e-6):.1f}")
    print(f"  first process (compiles kernels): ready in {cold:.1f} s")
    print(f"  second process (cached kernels):  ready in {warm:.2f} s; target < 2 s")
    per = {}
    base = m.eff.copy()
    m.par[M.PAR_ENERGY_BOUND] = 0.0
    m.par[M.PAR_VMAX] = 1e12          # without joints the bodies fall freely: keep every step
    m.par[M.PAR_WMAX] = 1e12
    for flag, name in ((M.EFF_RS_DAMPING, "damping"), (M.EFF_RS_STOPS, "stops"),
                       (M.EFF_RS_FRICTION, "friction"), (M.EFF_ROTSPRING, "torsion bars"),
                       (M.EFF_PINS, "joints"), (M.EFF_GRAVITY, "gravity")):
        m.eff[flag] = 0
        per[name] = step_cost_us(sim, n, repeats=3)[0]
    m.eff[:] = base
    print("  per-effect profile (cumulative: each line switches one more effect off):")
    prev = us
    for k, v in per.items():
        print(f"    without {k:<13s} {v:6.2f} us/step  (that effect: {prev - v:5.2f} us)")
        prev = v
    print(f"    integration, prescribed motion, energy, checks: {prev:.2f} us/step")
    save("bench_core", dict(us_per_step=us, samples_us=ts, dt=sim.dt,
                            cold_ready_s=cold, warm_ready_s=warm, profile_us=per, model=counts))


if __name__ == "__main__":
    main()
