"""`nposts calibrate BAG [BAG ...] --params LIST --out DIR`: estimate model parameters from rig
bags, with 95 % intervals and identifiability (docs/calibration.md).

Writes in DIR: calibration.json / calibration.md (estimates, intervals, identifiability,
correlations, singular values, cost), calibrated.yaml (the base scene with the identified
values: a vehicle file every command takes as its scene), before/<bag>/ and after/<bag>/
(the comparator's reports and plots with the start and the calibrated model).
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import yaml

from nposts_sim.errors import InputError

from .evaluate import BagWindow
from .params import KINDS, ParamSet, parse_names


def _replay_item(bag_window, scene):
    from nposts_sim.replay_cli import replay
    bw = BagWindow(*bag_window)
    return replay(bw.path, scene=scene, drive=bw.drive)


def write_outputs(out, pset, fit, bags, engine):
    from nposts_sim.compare.report import write_report
    from nposts_sim.replay_cli import _bag_label

    from .fit import calibrated_x
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    xc = calibrated_x(pset, fit)
    scene = pset.scene(xc)
    rows = []
    for j, n in enumerate(fit.names):
        ok = bool(fit.identifiable[j])
        rows.append({"name": n, "unit": pset.unit(n), "start": float(fit.x0[j]),
                     "estimate": float(fit.x[j]) if ok else None,
                     "ci95": [float(fit.x[j] - fit.half95[j]), float(fit.x[j] + fit.half95[j])]
                     if ok else None,
                     "sigma": float(fit.sigma[j]) if ok else None, "identifiable": ok,
                     "reason": fit.reason[j], "sensitivity": float(fit.sensitivity[j]),
                     "written": float(xc[j])})
    doc = {"bags": [dict(zip(BagWindow._fields, b)) for b in bags],
           "base_scene": pset.base.get("name"), "parameters": rows,
           "correlation": np.where(np.isfinite(fit.corr), fit.corr, None).tolist(),
           "singular_values_scaled": fit.singular_values.tolist(),
           "residual_sigma_deg": math.degrees(fit.s), "residual_lag1_autocorrelation": fit.rho, "rms_start_deg": math.degrees(fit.rms0),
           "rms_calibrated_deg": math.degrees(fit.rms), "residuals": fit.m,
           "function_evaluations": fit.nfev, "model_runs": fit.runs, "wall_s": fit.wall_s,
           "worker_cpu_s": fit.cpu_s, "simulated_s": fit.simulated_s,
           "full_jacobians": fit.jacobians, "broyden_updates": fit.updates,
           "grouped_jacobians": fit.grouped, "grouped_offset_sigma": fit.grouped_offset,
           "optimiser": fit.status, "engine": {"kind": engine.kind, "workers": engine.n_workers,
                                               "dashboard": engine.dashboard}}
    (out / "calibration.json").write_text(json.dumps(doc, indent=2) + "\n")
    (out / "calibrated.yaml").write_text(
        f"# calibrated by `nposts calibrate` from {', '.join(b[0] for b in bags)} on "
        f"{pset.base.get('name')}\n# (calibration.json beside this file: intervals, "
        "identifiability); unidentified parameters keep their start values\n"
        + yaml.safe_dump(scene, sort_keys=False))
    lines = [f"# Calibration of {pset.base.get('name')} from {len(bags)} bag(s)", "",
             f"RMS road-arm error {math.degrees(fit.rms0):.4f} deg -> {math.degrees(fit.rms):.4f} "
             f"deg; residual sigma {math.degrees(fit.s):.4f} deg over {fit.m} residuals; "
             f"{fit.runs} model runs, {fit.wall_s:.0f} s on {engine.n_workers} worker(s) "
             f"({engine.kind}).", "",
             "| parameter | unit | start | estimate | 95 % interval | identifiable |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        est = f"{r['estimate']:.5g}" if r["identifiable"] else "—"
        ci = (f"{r['ci95'][0]:.5g} .. {r['ci95'][1]:.5g}" if r["identifiable"] else r["reason"])
        lines.append(f"| {r['name']} | {r['unit']} | {r['start']:.5g} | {est} | {ci} | "
                     f"{'yes' if r['identifiable'] else 'no'} |")
    (out / "calibration.md").write_text("\n".join(lines) + "\n")
    # before / after comparator reports, two runs per bag on the engine
    items = [(b, pset.base) for b in bags] + [(b, scene) for b in bags]
    reps = engine.map(_replay_item_pair, items)
    for i, r in enumerate(reps):
        which = "before" if i < len(bags) else "after"
        label = _bag_label(bags[i % len(bags)][0]).replace("/", "_")
        write_report(out / which / label, r["report"], r["t"], r["measured"], r["simulated"],
                     meta=r["meta"], bag=False, layout=r["layout"])
    return doc


def _replay_item_pair(item):
    return _replay_item(*item)


def cmd_calibrate(a) -> int:
    from nposts_sim.engine import Engine

    from .fit import calibrate
    from nposts_sim.rig.files import layout_of_scene
    names = parse_names(a.params, layout_of_scene(a.scene))     # the base scene's wheels
    pset = ParamSet(a.scene, names)
    for b in a.bags:
        if not Path(b).exists():
            raise InputError(f"bag {b}: no such file or directory")
    bags = [tuple(BagWindow(str(b), a.drive, a.t0, a.t1)) for b in a.bags]
    log = lambda msg: print(msg, file=sys.stderr, flush=True)  # noqa: E731
    with Engine(workers=a.workers, scheduler=a.scheduler) as eng:
        fit = calibrate(pset, bags, eng, max_nfev=a.max_nfev, log=log, settle=a.settle,
                        jacobian=a.jacobian, every=a.jacobian_every)
        doc = write_outputs(a.out, pset, fit, bags, eng)
    print((Path(a.out) / "calibration.md").read_text())
    print(f"calibrated vehicle: {Path(a.out) / 'calibrated.yaml'}; reports in "
          f"{Path(a.out) / 'before'} and {Path(a.out) / 'after'}")
    return 0 if doc else 1


def add_parser(sub, name="calibrate", helptext=None):
    from nposts_sim.engine import add_engine_arguments
    from nposts_sim.cli_help import HelpFormatter
    p = sub.add_parser(name, help=helptext, description=__doc__.split("\n\n")[0],
                       formatter_class=HelpFormatter)
    p.add_argument("bags", nargs="+", metavar="BAG", help="rig bags with /lab/road_arm_states")
    p.add_argument("--params", required=True,
                   help="comma list of KIND[:WHEEL] (WHEEL a pattern, e.g. L*; no :WHEEL = every "
                        f"wheel); kinds: {', '.join(KINDS)}")
    p.add_argument("--scene", default="rig_harness",
                   help="base rig scene (start values; default rig_harness)")
    p.add_argument("--drive", choices=("measured", "commands"), default="measured",
                   help="post motion from the LVDTs (default) or the commands")
    p.add_argument("--t0", type=float, default=0.0, help="residual window start (s)")
    p.add_argument("--t1", type=float, default=None, help="residual window end (s)")
    p.add_argument("--max-nfev", type=int, default=20, help="optimiser's evaluations limit")
    p.add_argument("--settle", choices=("warm", "cold"), default="cold",
                   help="each trial settles from scratch (default) or from the base scene's "
                        "settled state (faster; its rest pose may differ within the friction "
                        "band: docs/calibration.md)")
    p.add_argument("--jacobian", choices=("fd", "broyden", "grouped"), default="fd",
                   help="full finite differences at every iterate (default), Broyden updates "
                        "between full ones, or grouped differences (one parameter of every "
                        "wheel per run, each arm's own columns) as a first stage, then the full "
                        "one's fit from there; the intervals always from a full one")
    p.add_argument("--jacobian-every", type=int, default=3,
                   help="with --jacobian broyden: a full Jacobian every K-th iterate (and after "
                        "a rejected step)")
    p.add_argument("--out", required=True)
    add_engine_arguments(p)
    p.set_defaults(func=cmd_calibrate)
    return p
