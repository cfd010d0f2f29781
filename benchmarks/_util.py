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
