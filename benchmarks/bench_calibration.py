"""The 4 x 12 parameter calibration on two 15 s lab-twin bags, on the Dask engine.

    ./nposts.sh python benchmarks/bench_calibration.py [--workers 2] [--max-nfev 20]
        [--params stiffness,damping,friction,pan_x] [--bags bags/shake_70mm_1.0hz ...]
        [--scene rig_harness] [--settle cold|warm] [--jacobian fd|broyden|grouped]
        [--t1 15]

Base scene rig_harness (the lab twin less its hidden factors), drive = the bags' LVDTs. The
lab twin's truths (config/scenes/lab_twin.yaml): stiffness factor = its stiffness_factor,
damping = its damping_factor, friction = the data sheet's moment, pan position 0. Prints per
Jacobian the wall time and the model runs, then the estimates against the truths and the
wall-time model T = (jacobians x (n + 1) + extra evaluations) x t_run / workers. Writes
results/calibration_bench.json and the calibration's outputs to results/calibration_bench/.
The machine's load (uptime) is printed before and after: the machine is shared.

With --jacobian grouped it also prints, at the grouped optimiser's end point (where the full
Jacobian is taken), what the grouped Jacobian neglects (calib/jacobian.py coupling: per kind
the median and largest off-arm share and own-arm error of the columns), and, from that full
Jacobian's rows, the intervals a shorter residual window would give (the runs are causal: the
first T seconds of a 15 s run are a T-second run), with the fit's residual sigma.
"""
import argparse
import os
import time

import numpy as np

from _util import OUT, save


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-nfev", type=int, default=20)
    ap.add_argument("--params", default="stiffness,damping,friction,pan_x")
    ap.add_argument("--scene", default="rig_harness")
    ap.add_argument("--settle", choices=("cold", "warm"), default="cold")
    ap.add_argument("--jacobian", choices=("fd", "broyden", "grouped"), default="fd")
    ap.add_argument("--t1", type=float, default=None, help="residual window end (s)")
    ap.add_argument("--bags", nargs="+", default=["bags/shake_70mm_1.0hz", "bags/shake_70mm_1.5hz"])
    a = ap.parse_args()
    from nposts_sim.calib.cli import write_outputs
    from nposts_sim.calib.evaluate import BagWindow
    from nposts_sim.calib.fit import Evaluator, calibrate
    from nposts_sim.calib.params import ParamSet, parse_names
    from nposts_sim.rig.layout import rig_layout
    WHEELS = rig_layout().post_order
    from nposts_sim.engine import Engine
    from nposts_sim.paths import load_yaml, config_file
    twin = load_yaml(config_file("scenes/lab_twin.yaml"))["rig"]["lab_twin"]
    pset = ParamSet(a.scene, parse_names(a.params))
    truth = []
    for n in pset.names:
        kind, _, w = n.partition(":")
        i = WHEELS.index(w) if w else None
        truth.append({"stiffness": lambda: twin["stiffness_factor"][i],
                      "damping": lambda: twin["damping_factor"][i],
                      "friction": lambda: pset.nominal_friction,
                      "pan_x": lambda: 0.0, "contact_stiffness": lambda: 1.0}[kind]())
    truth = np.array(truth)
    bags = [tuple(BagWindow(b, t1=a.t1)) for b in a.bags]
    load0 = os.getloadavg()
    print(f"load average before: {load0}")
    marks = []
    t0 = time.perf_counter()

    def log(msg):
        marks.append(time.perf_counter() - t0)
        print(msg, flush=True)

    extra = {}
    with Engine(workers=a.workers) as eng:
        ev = Evaluator(pset, bags, eng, settle=a.settle)
        fit = calibrate(pset, bags, eng, max_nfev=a.max_nfev, log=log, settle=a.settle,
                        jacobian=a.jacobian, ev=ev)
        wall = time.perf_counter() - t0
        load1 = os.getloadavg()
        cpu = ev.cpu_s
        if a.jacobian == "grouped":
            extra = _grouped_figures(ev, pset, fit)
        write_outputs(OUT / "calibration_bench", pset, fit, bags, eng)
    err = fit.x - truth
    inside = np.abs(err) <= fit.half95
    print(f"{len(pset.names)} parameters, {fit.runs} model runs, {fit.nfev} evaluations, "
          f"{wall:.0f} s wall on {a.workers} workers; RMS {np.degrees(fit.rms0):.4f} -> "
          f"{np.degrees(fit.rms):.4f} deg")
    print(f"worker CPU {cpu:.0f} s ({cpu / fit.runs:.2f} s per run; CPU / {a.workers} = "
          f"{cpu / a.workers / 60:.1f} min: the wall time on {a.workers} idle cores); "
          f"wall {wall / 60:.1f} min at load {load0[0]:.1f} -> {load1[0]:.1f}")
    print(f"Jacobians: {fit.jacobians} full, {fit.grouped} grouped, {fit.updates} Broyden; "
          f"the grouped stage's end point {fit.grouped_offset:.3g} sigma from the estimate")
    print(f"identified {int(fit.identifiable.sum())}/{len(pset.names)}; truth inside the 95 % "
          f"interval for {int((inside & fit.identifiable).sum())} of them")
    for j, n in enumerate(pset.names):
        print(f"  {n:>16}: truth {truth[j]:.5g}  estimate {fit.x[j]:.5g} +- {fit.half95[j]:.3g}"
              f"  {'' if fit.identifiable[j] else 'NOT identified: ' + fit.reason[j]}")
    print(f"load average after: {load1}")
    save(f"calibration_bench_{a.scene}_{a.settle}_{a.jacobian}", {**extra,
        "worker_cpu_s": cpu, "jacobians": fit.jacobians, "grouped": fit.grouped,
        "grouped_offset_sigma": fit.grouped_offset, "scene": a.scene, "settle": a.settle,
        "jacobian": a.jacobian, "t1": a.t1, "simulated_s": fit.simulated_s,
        "params": pset.names, "truth": truth.tolist(), "estimate": fit.x.tolist(),
        "half95": fit.half95.tolist(), "identifiable": fit.identifiable.tolist(),
        "reason": fit.reason, "runs": fit.runs, "nfev": fit.nfev, "wall_s": wall,
        "jacobian_marks_s": marks, "workers": a.workers, "rms0_deg": np.degrees(fit.rms0),
        "rms_deg": np.degrees(fit.rms), "status": fit.status, "load_before": load0,
        "load_after": load1})


def _grouped_figures(ev, pset, fit):
    """Coupling at the grouped end point and intervals against the residual window's length."""
    from nposts_sim.calib.fit import uncertainty
    from nposts_sim.calib.jacobian import coupling
    x = fit.x_grouped
    Jf, Jg = ev.jac(x), ev.grouped_jac(x)        # both cached (the stages' Jacobians there)
    off, own, tot = coupling(Jf, Jg, pset.param_arm, ev.row_arm)
    kinds = [n.partition(":")[0] for n in pset.names]
    out = {"coupling": {}}
    print("what the grouped Jacobian neglects (per kind over its wheels: median / max):")
    for k in dict.fromkeys(kinds):
        sel = np.array([kk == k for kk in kinds])
        row = {q: [float(np.median(v[sel])), float(np.max(v[sel]))]
               for q, v in (("off_arm", off), ("own_arm", own), ("total", tot))}
        out["coupling"][k] = row
        print(f"  {k:>10}: off-arm share {row['off_arm'][0]:.3f} / {row['off_arm'][1]:.3f}, "
              f"own-arm error {row['own_arm'][0]:.3f} / {row['own_arm'][1]:.3f}, "
              f"column error {row['total'][0]:.3f} / {row['total'][1]:.3f}")
    r = ev.fun(fit.x)
    t_rows = np.concatenate([np.repeat(t, m.shape[1]) for t, m in ev.meas])
    out["window"] = {}
    print("intervals against the residual window 0..T of each bag (full J, the fit's sigma):")
    for T in (4.0, 6.0, 8.0, 10.0, 12.0, 15.0):
        rows = t_rows <= T + 1e-9
        u = uncertainty(Jf[rows], r[rows], pset.scale, pset.resolution, pset.names)
        half, ok = u[1], u[2]
        per = {k: float(np.median(half[np.array([kk == k for kk in kinds])])) for k in
               dict.fromkeys(kinds)}
        out["window"][T] = {"identifiable": int(ok.sum()), "median_half95": per}
        print(f"  T {T:4.0f} s: {int(ok.sum())}/{len(ok)} identifiable; median half-width "
              + ", ".join(f"{k} {v:.3g}" for k, v in per.items()))
    return out


if __name__ == "__main__":
    main()
