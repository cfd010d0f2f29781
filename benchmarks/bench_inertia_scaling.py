"""Selective inertia scaling (`rig: {inertia_scaling: N}`): what it buys in time step and
speed and what it costs in accuracy, on the default contact scene and the bolted scene.

One process; the cost of every variant is measured in alternating rounds (the 2-core machine
is shared and noisy) with benchmarks/_util.py step_cost_us (settled rig, posts held), medians
over rounds; the accuracy on the study's three inputs against the study's converged reference
(nposts_sim/study_cli.py: dt at 1/4 of the stable limit, 288 x 6 points, the whole tyre).
Variants marked "forced" run above the stable estimate (solver.force_dt): they show what the
estimate leaves on the table, they are not offered settings.

    ./nposts.sh python benchmarks/bench_inertia_scaling.py [--rounds 5] [--quick]

Measured (7 rounds, results/bench_inertia_scaling.json): the estimate grows 12 % with x16
(2.93e-4 -> 3.29e-4 s; the step taken 2.87e-4 -> 3.25e-4 s, a whole number per 205 Hz
sample), default scene RTF 6.8 -> 7.7, bolted 39.5 -> 46.4, errors unchanged to 0.007 deg.
The arm's estimate is then set by what scaling must not touch: its moment about y (0.77 kg
m^2, in the pins' mobility and under the 2e6 N m/rad stops of its torsion-bar element).
Forced steps show the estimate is 1.7-2x conservative: stable on the three inputs at 5.42e-4 s
unscaled and 6.10e-4 s at x16 (both with errors as at the estimate), unscaled also at 6.10e-4 s
bolted and on the stop-reaching run in contact; at 6.97e-4 s the unscaled rig fails within 0.04 s (a pin mode: the bolted rig fails
the same way), x4 / x16 pass it bolted and fail at 4.6 / 4.0 s in the stop-reaching run on a
wheel in contact (a 2 mm asperity stick fails at the same instant: not the asperity spring).
"""
import argparse
import statistics
import time

from _util import save, step_cost_us

from nposts_sim.rig.layout import rig_layout

SAMPLE = 1.0 / rig_layout().sample_rate_hz     # the reference rig's sample period


def variants():
    v = []
    for s in (1, 4, 16):
        v.append((f"contact x{s}", {"inertia_scaling": s}, {}))
    v.append(("contact x16 safety 1.0", {"inertia_scaling": 16}, {"safety": 1.0}))
    v.append(("rig_fast (216 pts, safety 1.0)",
              {"contact_points_around": 72, "contact_points_across": 3}, {"safety": 1.0}))
    v.append(("rig_fast + x16", {"contact_points_around": 72, "contact_points_across": 3,
                                 "inertia_scaling": 16}, {"safety": 1.0}))
    v.append(("contact x1 forced dt 5.42e-4", {}, {"dt": SAMPLE / 9, "force_dt": True}))
    v.append(("contact x16 forced dt 6.10e-4", {"inertia_scaling": 16},
              {"dt": SAMPLE / 8, "force_dt": True}))
    for s in (1, 4, 16):
        v.append((f"bolted x{s}", {"variant": "bolted", "inertia_scaling": s}, {}))
    return v


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--quick", action="store_true",
                    help="the study's quick reference (one run, 8 s)")
    a = ap.parse_args()
    from nposts_sim import study_cli as S
    runs = S.QUICK_RUNS if a.quick else S.RUNS
    duration = 8.0 if a.quick else 9.0
    ref_opts = {"contact_arc_deg": 360.0}
    if not a.quick:
        ref_opts.update(contact_points_around=288, contact_points_across=6)
    t0 = time.perf_counter()
    ref, _ = S._run_setting(S._scene(ref_opts, {"safety": 0.2}, ()), runs, 1, duration)
    bref, _ = S._run_setting(S._scene({"variant": "bolted"}, {"safety": 0.2}, ()), runs, 1,
                             duration)
    print(f"references ({time.perf_counter() - t0:.0f} s): contact {ref[runs[0]]['dt']:.3e} s, "
          f"bolted {bref[runs[0]]['dt']:.3e} s")
    rows, sess = {}, {}
    for label, rig, solver in variants():
        cur, ss = S._run_setting(S._scene(rig, solver, ()), runs, 1, duration)
        sess[label] = ss
        b = ss.sim.built
        score = S._score(ref, cur)
        row = {"dt_s": ss.dt, "dt_estimate_s": b.dt_limit, "dt_body": b.dt_body,
               "dt_element": b.dt_element, "runs": score}
        if label.startswith("bolted"):
            row["runs_vs_bolted_reference"] = S._score(bref, cur)
        rows[label] = row
        print(f"  {label:32s} dt {ss.dt:.3e} s (estimate {b.dt_limit:.3e}: {b.dt_element} on "
              f"{b.dt_body}); RMS err " + " / ".join(
                  f"{r['rms_error_deg']:.3f}" for r in score.values()) + " deg", flush=True)
    samples = {k: [] for k in rows}
    for r in range(a.rounds):                       # alternate the variants round by round
        for label in rows:
            us, _ = step_cost_us(sess[label].sim, a.steps, repeats=1)
            samples[label].append(us)
        print(f"  cost round {r + 1}/{a.rounds} done", flush=True)
    print(f"\n| variant | dt (s) | limit (estimate) | us/step | RTF | RMS err deg "
          f"({' / '.join(runs)}) | % of p-p |")
    print("|---|---|---|---|---|---|---|")
    for label, row in rows.items():
        us = statistics.median(samples[label])
        row.update(us_per_step=us, rtf=row["dt_s"] / (us * 1e-6), us_samples=samples[label])
        errs = " / ".join(f"{r['rms_error_deg']:.3f}" for r in row["runs"].values())
        pct = " / ".join(f"{r['rms_error_pct_of_p2p']:.1f}" for r in row["runs"].values())
        extra = ""
        if "runs_vs_bolted_reference" in row:
            extra = " (vs bolted ref: " + " / ".join(
                f"{r['rms_error_deg']:.4f}" for r in row["runs_vs_bolted_reference"].values()) + ")"
        print(f"| {label} | {row['dt_s']:.3e} | {row['dt_element']} | {us:.1f} | "
              f"{row['rtf']:.2f} | {errs}{extra} | {pct} |")
    save("bench_inertia_scaling", {"runs": list(runs), "rounds": a.rounds, "steps": a.steps,
                                   "variants": rows})


if __name__ == "__main__":
    main()
