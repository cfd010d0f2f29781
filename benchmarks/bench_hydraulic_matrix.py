"""The 38-run matrix on servo-hydraulic posts: post tracking error against the excitation
frequency, one curve per run family (shake / pitch, amplitude), with the vehicle loading the
posts through the wheel-pan contact.

    ./nposts.sh python benchmarks/bench_hydraulic_matrix.py [--workers 2] [--from DIR]

Runs `nposts matrix --scene rig_hydraulic` (or reads DIR/matrix.json of such a run) and writes
results/matrix_hydraulic.md (the matrix table with the tracking column),
results/hydraulic_tracking.json and results/hydraulic_tracking.png. Figures are printed, never
asserted.
"""
import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _util import OUT, save  # noqa: E402


def families(rows):
    """(kind, amplitude mm) -> sorted [(f Hz, RMS mm, peak mm)] over the harmonic runs."""
    from nposts_sim.rig.excitations import run_by_name
    fam = {}
    for r in rows:
        if not r.get("stable") or "post_tracking_rms_all_mm" not in r:
            continue
        spec = run_by_name(r["run"])
        if not spec.is_harmonic:
            continue
        key = f"{spec.kind} {1e3 * spec.amplitude_m:.0f} mm"
        fam.setdefault(key, []).append((spec.freq_hz, r["post_tracking_rms_all_mm"],
                                        r["post_tracking_peak_all_mm"]))
    return {k: sorted(v) for k, v in sorted(fam.items())}


def plot(fam, path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(7, 5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    for key, pts in fam.items():
        f = [p[0] for p in pts]
        ax.loglog(f, [p[1] for p in pts], "o-", label=key)
    ax.set_xlabel("excitation frequency (Hz)")
    ax.set_ylabel("post tracking error, RMS over all posts (mm)")
    ax.set_title("servo-hydraulic posts under the vehicle (rig_hydraulic, 38-run matrix)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--from", dest="src", help="a finished `nposts matrix --scene rig_hydraulic` folder")
    a = ap.parse_args()
    wall = None
    if a.src:
        src = Path(a.src)
        if not (src / "matrix.json").exists():
            sys.exit(f"bench_hydraulic_matrix: no matrix.json in {src}")
    else:
        from nposts_sim.rig.excitations import matrix_runs
        from nposts_sim.rig.matrix import run_matrix
        src = Path(tempfile.mkdtemp(prefix="nposts_hyd_matrix_"))
        t0 = time.perf_counter()
        run_matrix("rig_hydraulic", matrix_runs(), src, workers=a.workers, plot=False)
        wall = time.perf_counter() - t0
    rows = json.loads((src / "matrix.json").read_text())
    fam = families(rows)
    print(f"{'family':<14} " + "  ".join("f Hz  RMS mm  peak mm".split("  ")))
    for key, pts in fam.items():
        for f, rms, peak in pts:
            print(f"{key:<14} {f:5.2f} {rms:7.3f} {peak:8.2f}")
    stable = sum(1 for r in rows if r.get("stable"))
    print(f"{stable} of {len(rows)} runs stable" + (f", {wall:.0f} s wall on {a.workers} workers" if wall else ""))
    OUT.mkdir(exist_ok=True)
    shutil.copyfile(src / "matrix.md", OUT / "matrix_hydraulic.md")
    plot(fam, OUT / "hydraulic_tracking.png")
    save("hydraulic_tracking", {"families": fam, "stable": stable, "runs": len(rows), "wall_s": wall,
                                "ramps": {r["run"]: [r.get("post_tracking_rms_all_mm"),
                                                     r.get("post_tracking_peak_all_mm")]
                                          for r in rows if r["run"].startswith("ramp")}})


if __name__ == "__main__":
    main()
