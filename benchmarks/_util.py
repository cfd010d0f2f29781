"""Shared helpers for the benchmark scripts (figures printed, never asserted)."""
import json
import statistics
import time
from pathlib import Path

OUT = Path(__file__).resolve().parent / "results"


def median_time(fn, repeats=5):
    """Median wall time of fn() over repeats (after one warm-up call)."""
    fn()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), ts


def save(name, data):
    OUT.mkdir(exist_ok=True)
    (OUT / f"{name}.json").write_text(json.dumps(data, indent=2, default=float))
    print(f"(figures saved to {OUT / (name + '.json')})")


def step_cost_us(sim, n_steps, repeats=5):
    """Median us per step of sim's jitted loop over n_steps from its current state (posts held,
    nothing recorded), and the per-repeat samples; the state is restored before each repeat."""
    import numpy as np

    from nposts_sim.core.step import run_steps
    m = sim.model
    drive = np.zeros((n_steps + 1, len(m.pr_body), 3))
    rec = sim._empty_rec()
    snap = sim.snapshot()

    def go():
        sim.restore(snap)
        run_steps(m, sim.state, sim.cm, sim.cs, sim.hm, sim.hs, drive, n_steps, 10 ** 9, rec, False)

    med, ts = median_time(go, repeats)
    return med / n_steps * 1e6, [x / n_steps * 1e6 for x in ts]
