"""Contact fidelity across the test matrix (issue 13): every frequency of the shake and pitch
series at 40 and 70 mm, each contact setting against a converged reference.

Per run and setting: RMS road-arm error over the run as % of the reference's mean arm
peak-to-peak (targets: <= 0.5 % on runs that stay off the stops, <= 1 % on runs whose wheels
reach them in the reference), and the hull's surge spectrum against the reference's: a
"spurious peak" is a spectral line of the setting's surge above 10 % of the reference's
largest line and more than 3x the reference's amplitude at that frequency (the rolling
detent's mode shows up this way, docs/contact.md). Cost: us per step of the settled rig
(posts held) for every setting, measured in alternating rounds in this one process on one
core (benchmarks/_util.step_cost_us), RTF = dt / cost.

    ./nposts.sh python benchmarks/bench_contact_fidelity.py [--duration 5] [--ramp 1] [--workers 2]

Runs are the matrix's own (15 s, 3 s amplitude ramps; shortened runs with 1 s ramps excite
the nearly neutral surge and gave a different picture, docs/contact.md section 4). Reference:
plain points 288 x 2 at safety 0.4 (half the default step); its agreement with the study's
reference (points 288 x 6, safety 0.2) is printed for --check runs as a check of convergence.
Each run's result is cached in results/cache/contact_fidelity/ (delete it after a model
change); a run stopped by the solver's checks is reported as unstable. Figures:
results/contact_fidelity.json, results/contact_fidelity.png, results/contact_fidelity.md.
"""
import argparse
import json
import os
import statistics
import time
from multiprocessing import get_context

import numpy as np

from _util import OUT, save, step_cost_us

CACHE = OUT / "cache" / "contact_fidelity"   # per-run results (not in git)

REF = ("reference: strips 288x4 dt/2", {"contact_tread": "strips", "contact_points_around": 288,
                                         "contact_points_across": 4}, {"safety": 0.4})
CHECK = ("points 288x6 safety 0.2 (the study's reference)", {"contact_tread": "points", "contact_points_around": 288,
                                                            "contact_points_across": 6}, {"safety": 0.2})
SETTINGS = [
    ("points 144x4 (old default)", {"contact_tread": "points", "contact_points_around": 144,
                                    "contact_points_across": 4}, {}),
    ("points 288x2", {"contact_tread": "points", "contact_points_around": 288, "contact_points_across": 2}, {}),
    ("strips 144x4", {"contact_tread": "strips", "contact_points_around": 144, "contact_points_across": 4}, {}),
    ("strips 72x2", {"contact_tread": "strips", "contact_points_around": 72, "contact_points_across": 2}, {}),
]


def matrix_subset():
    from nposts_sim.rig.excitations import matrix_runs
    return [r.name for r in matrix_runs()
            if r.kind in ("shake", "pitch") and round(r.amplitude_m * 1000) in (40, 70)]


_SESS = {}


def _session(label, rig_opts, solver_opts):
    from nposts_sim.rig.session import RigSession
    from nposts_sim.study_cli import _scene
    if label not in _SESS:
        _SESS.clear()
        _SESS[label] = RigSession(_scene(rig_opts, solver_opts, ()), force_dt=True)
    return _SESS[label]


def bench_run(run, duration, ramp):
    from nposts_sim.rig.excitations import run_by_name
    return run_by_name(run)._replace(duration_s=duration, env_ramp_s=ramp)


def _cache_file(label, run, duration, ramp):
    slug = "".join(ch if ch.isalnum() else "_" for ch in label)
    return CACHE / slug / f"{run}_{duration:g}s_{ramp:g}s.npz"


def _one(task):
    """All runs of one setting in one worker (one settle per setting and process). Each run's
    result is kept in CACHE (a rerun with the same code reuses it; delete CACHE after a change
    of the model). A run the solver reports unstable is recorded as such and scored as failed."""
    label, rig_opts, solver_opts, runs, duration, ramp = task
    from nposts_sim.core.errors import SolverInstability
    from nposts_sim.rig.runner import simulate
    out = []
    for run in runs:
        f = _cache_file(label, run, duration, ramp)
        if f.exists():
            with np.load(f, allow_pickle=False) as z:
                r = {k: (z[k] if z[k].ndim else z[k].item()) for k in z.files}
            out.append((label, run, r))
            continue
        sess = _session(label, rig_opts, solver_opts)
        try:
            res = simulate(sess, bench_run(run, duration, ramp))
        except SolverInstability as exc:
            r = {"unstable": str(exc)}
            print(f"  {label:36s} {run:20s} UNSTABLE: {exc}", flush=True)
        else:
            b = res.body_names
            n_posts = sess.n_posts          # the first contact rows: the wheels on their pans
            stops = int(np.sum(res.contacts[:, :n_posts, 1] > 0)) if res.contacts.shape[1] else 0
            r = {"t": res.t, "theta": sess.series(res)[..., 0],
                 "surge": res.x[:, b.index("hull"), 0], "stop_samples": stops,
                 "wall": res.wall_time_s, "steps": res.steps, "dt": sess.dt,
                 "energy_error": float(np.max(np.abs(res.energy_ratio - 1.0)))}
            print(f"  {label:36s} {run:20s} {res.wall_time_s:6.1f} s", flush=True)
        f.parent.mkdir(parents=True, exist_ok=True)
        np.savez(f, **r)
        out.append((label, run, r))
    return out


def surge_lines(t, x, t0=1.0):
    """Amplitude spectrum (m) of the hull surge after t0 s (mean removed, Hann window)."""
    m = t >= t0
    y = x[m] - x[m].mean()
    w = np.hanning(len(y))
    a = np.abs(np.fft.rfft(y * w)) * 2.0 / w.sum()
    return np.fft.rfftfreq(len(y), t[1] - t[0]), a


def spurious_peaks(f, a, a_ref, fmax=6.0):
    """Frequencies (Hz) of lines in a above 10 % of max(a_ref) and 3x a_ref there."""
    sel = (f > 0.05) & (f < fmax)
    thr = 0.1 * a_ref[sel].max()
    pk = [i for i in np.nonzero(sel)[0][1:-1]
          if a[i] >= a[i - 1] and a[i] >= a[i + 1] and a[i] > thr and a[i] > 3.0 * a_ref[i]]
    return [round(float(f[i]), 2) for i in pk]


def score(ref, cur):
    if "unstable" in ref:
        raise SystemExit(f"the reference is unstable: {ref['unstable']}")
    if "unstable" in cur:
        return {"rms_pct": float("inf"), "rms_deg": float("inf"), "surge_pp_mm": float("nan"),
                "ref_surge_pp_mm": float(1e3 * np.ptp(ref["surge"])), "spurious_surge_peaks_hz": [],
                "unstable": cur["unstable"]}
    n = min(len(ref["t"]), len(cur["t"]))
    err = np.degrees(cur["theta"][:n] - ref["theta"][:n])
    p2p = np.degrees(np.ptp(ref["theta"][:n], axis=0)).mean()
    f, a_ref = surge_lines(ref["t"][:n], ref["surge"][:n])
    _, a = surge_lines(cur["t"][:n], cur["surge"][:n])
    return {"rms_pct": float(100 * np.sqrt(np.mean(err ** 2)) / p2p),
            "rms_deg": float(np.sqrt(np.mean(err ** 2))),
            "surge_pp_mm": float(1e3 * np.ptp(cur["surge"][:n])),
            "ref_surge_pp_mm": float(1e3 * np.ptp(ref["surge"][:n])),
            "spurious_surge_peaks_hz": spurious_peaks(f, a, a_ref)}


def costs(rounds, steps):
    """us/step per setting (settled rig, posts held), alternating rounds, one process."""
    from nposts_sim.rig.session import RigSession
    from nposts_sim.study_cli import _scene
    sims = [(lab, RigSession(_scene(ro, so, ()), force_dt=True).sim) for lab, ro, so in SETTINGS]
    per = {lab: [] for lab, _ in sims}
    for _ in range(rounds):
        for lab, sim in sims:
            us, _ = step_cost_us(sim, steps, repeats=1)
            per[lab].append(us)
    return {lab: {"us_per_step": statistics.median(v), "rounds": v, "dt_s": sim.dt,
                  "rtf": sim.dt / (statistics.median(v) * 1e-6)} for (lab, sim), v in zip(sims, per.values())}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=15.0, help="run length (s; the matrix: 15)")
    ap.add_argument("--ramp", type=float, default=3.0, help="amplitude envelope ramps (s; the matrix: 3)")
    ap.add_argument("--check", default="shake_40mm_1.0hz,shake_70mm_1.5hz",
                    help="runs on which the old reference (plain points 288x6) is also run")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--only", default="", help="comma-separated run names (default: all)")
    ap.add_argument("--ref-points", default="288x2", help="reference resolution AROUNDxACROSS")
    ap.add_argument("--ref-tread", default="points", choices=("strips", "points"))
    ap.add_argument("--ref-safety", type=float, default=0.4)
    a = ap.parse_args()
    runs = a.only.split(",") if a.only else matrix_subset()
    checks = [r for r in a.check.split(",") if r in runs]
    global REF
    if a.ref_points:
        n, w = (int(v) for v in a.ref_points.split("x"))
        REF = (f"reference: {a.ref_tread} {n}x{w} safety {a.ref_safety:g}",
               dict(REF[1], contact_tread=a.ref_tread, contact_points_around=n, contact_points_across=w),
               {"safety": a.ref_safety})
    tasks = [(lab, ro, so, runs, a.duration, a.ramp) for lab, ro, so in [REF] + SETTINGS]
    if checks:
        tasks.append((CHECK[0], CHECK[1], CHECK[2], checks, a.duration, a.ramp))
    t0 = time.perf_counter()
    out = {}
    ctx = get_context("spawn")
    with ctx.Pool(a.workers) as pool:
        for rows in pool.imap_unordered(_one, tasks, chunksize=1):
            for lab, run, r in rows:
                out.setdefault(lab, {})[run] = r
    print(f"simulated in {time.perf_counter() - t0:.0f} s on {a.workers} workers")
    ref = out[REF[0]]
    table = {}
    for lab, _, _ in [CHECK] + SETTINGS:
        table[lab] = {}
        for run in (checks if lab == CHECK[0] else runs):
            row = score(ref[run], out[lab][run])
            row["ref_reaches_stops"] = ref[run]["stop_samples"] > 0
            row["target_pct"] = 1.0 if row["ref_reaches_stops"] else 0.5
            row["energy_error"] = out[lab][run].get("energy_error", float("nan"))
            table[lab][run] = row
    cost = costs(a.rounds, a.steps)
    print(f"\n{'run':20s} stops  " + "  ".join(f"{lab[:22]:>22s}" for lab, _, _ in SETTINGS))
    for run in runs:
        cells = []
        for lab, _, _ in SETTINGS:
            r = table[lab][run]
            flag = "" if r["rms_pct"] <= r["target_pct"] else " !"
            pk = "*" if r["spurious_surge_peaks_hz"] else " "
            cells.append("      unstable      " if "unstable" in r else
                         f"{r['rms_pct']:7.2f} %{pk} {r['surge_pp_mm']:5.1f}mm{flag:2s}")
        print(f"{run:20s} {'yes' if table[SETTINGS[0][0]][run]['ref_reaches_stops'] else 'no ':5s}  "
              + "  ".join(f"{c:>22s}" for c in cells))
    print("(RMS arm error as % of the reference's mean arm p-p; * = a surge line the reference lacks; "
          "! = above the target)")
    for run in checks:
        r = table[CHECK[0]][run]
        print(f"convergence check, {run}: {CHECK[0]} against the reference: {r['rms_pct']:.2f} % "
              f"(surge p-p {r['surge_pp_mm']:.1f} mm, reference {r['ref_surge_pp_mm']:.1f} mm)")
    summary = {}
    for lab, _, _ in [CHECK] + SETTINGS:
        rows = table[lab].values()
        ok = [r for r in rows if "unstable" not in r]
        summary[lab] = {"max_pct_off_stops": max([r["rms_pct"] for r in ok if not r["ref_reaches_stops"]], default=0.0),
                        "max_pct_on_stops": max([r["rms_pct"] for r in ok if r["ref_reaches_stops"]], default=0.0),
                        "unstable_runs": [k for k, r in table[lab].items() if "unstable" in r],
                        "runs_above_target": [k for k, r in table[lab].items() if r["rms_pct"] > r["target_pct"]],
                        "runs_with_spurious_surge": [k for k, r in table[lab].items() if r["spurious_surge_peaks_hz"]],
                        **cost.get(lab, {})}
        s = summary[lab]
        print(f"{lab:36s} max {s['max_pct_off_stops']:.2f} % off / {s['max_pct_on_stops']:.2f} % on the stops, "
              f"{len(s['runs_above_target'])} above target, {len(s['runs_with_spurious_surge'])} with spurious "
              f"surge, {len(s['unstable_runs'])} unstable" + (f", {s['us_per_step']:.1f} us/step, RTF {s['rtf']:.2f}" if "rtf" in s else ""))
    save("contact_fidelity", {"duration_s": a.duration, "env_ramp_s": a.ramp, "runs": runs, "reference": REF[0], "table": table,
                              "summary": summary, "cpu_count": os.cpu_count()})
    _plot(runs, table, out, ref)
    _markdown(runs, table, summary, a.duration)
    print(f"(total {time.perf_counter() - t0:.0f} s)")


def _plot(runs, table, out, ref):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 1, figsize=(11, 8))
    x = np.arange(len(runs))
    for k, (lab, _, _) in enumerate(SETTINGS):
        ax[0].semilogy(x, [max(table[lab][r]["rms_pct"], 1e-3) for r in runs], "o-", label=lab, ms=4)
    ax[0].axhline(0.5, color="k", ls=":", lw=0.8)
    ax[0].axhline(1.0, color="k", ls="--", lw=0.8)
    ax[0].set_xticks(x, runs, rotation=70, fontsize=7)
    ax[0].set_ylabel("RMS arm error, % of mean p-p")
    ax[0].legend(fontsize=7)
    run = "shake_40mm_1.0hz" if "shake_40mm_1.0hz" in runs else runs[0]
    f, a = surge_lines(ref[run]["t"], ref[run]["surge"])
    ax[1].semilogy(f, 1e3 * a + 1e-6, "k", lw=2, label=REF[0])
    for lab, _, _ in SETTINGS:
        if "unstable" in out[lab][run]:
            continue
        f, a = surge_lines(out[lab][run]["t"], out[lab][run]["surge"])
        ax[1].semilogy(f, 1e3 * a + 1e-6, lw=1, label=lab)
    ax[1].set_xlim(0, 6)
    ax[1].set_xlabel("Hz")
    ax[1].set_ylabel(f"hull surge amplitude, mm ({run})")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(OUT / "contact_fidelity.png", dpi=110)


def _markdown(runs, table, summary, duration):
    labs = [lab for lab, _, _ in SETTINGS]
    lines = [f"# Contact fidelity ({duration:g} s runs, against {REF[0]})", "",
             "| run | reaches stops | " + " | ".join(labs) + " |", "|---|---|" + "---|" * len(labs)]
    for run in runs:
        cells = []
        for lab in labs:
            r = table[lab][run]
            cells.append("unstable (stopped by the solver's checks)" if "unstable" in r else
                         f"{r['rms_pct']:.2f} %" + (" (surge line)" if r["spurious_surge_peaks_hz"] else ""))
        lines.append(f"| {run} | {'yes' if table[labs[0]][run]['ref_reaches_stops'] else 'no'} | " + " | ".join(cells) + " |")
    lines += ["", "| setting | max % off the stops | max % on the stops (stable runs) | above target | spurious surge | unstable | us/step | RTF |",
              "|---|---|---|---|---|---|---|---|"]
    for lab in [CHECK[0]] + labs:
        s = summary[lab]
        lines.append(f"| {lab} | {s['max_pct_off_stops']:.2f} | {s['max_pct_on_stops']:.2f} | "
                     f"{len(s['runs_above_target'])} | {len(s['runs_with_spurious_surge'])} | {len(s['unstable_runs'])} | "
                     f"{s.get('us_per_step', float('nan')):.1f} | {s.get('rtf', float('nan')):.2f} |")
    (OUT / "contact_fidelity.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
