"""`nposts replay BAG`: drive the model with a bag's recorded post motion and compare the
simulated road-arm angles with the measured ones (/lab/road_arm_states).

Steps: read the bag (read_rig_bag, optional mapping for foreign bags) -> post motion from
the commands (/rig/post_commands) or the measured post displacements (/rig/post_states),
times relative to the first sample of that stream, interpolated by a cubic spline (z, z', z''
are the spline and its exact derivatives, so velocity and acceleration are consistent) ->
simulate on the settled rig from t = 0 -> compare_arms (simulated resampled onto the
measured samples on the overlap) -> write_report.

Excitation for the metrics (kind, frequency, steady window), first match wins:
1. ``--run NAME`` (a Table 1 run name), 2. a run name contained in the bag's name
(``bags/shake_70mm_1.0hz_sqlite3`` -> shake_70mm_1.0hz), 3. the post motion itself: dominant
frequency of the summed post spectra (harmonic if most of the power is at that frequency,
else ramp). A record much shorter than its named run (an excerpt) is analysed as a whole
(ramp_s = 0).
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from nposts_sim.cli_help import HelpFormatter
from nposts_sim.errors import InputError, NpostsError
from nposts_sim.limits import MAX_DRIVE_S

DRIVES = ("commands", "measured")


# --------------------------------------------------------------------------- analysis
def _bag_label(path) -> str:
    p = Path(path)
    if p.is_file() or p.suffix in (".mcap", ".db3"):
        return f"{p.parent.name}/{p.stem}"
    return p.name


def run_from_name(label: str):
    """The longest Table 1 run name contained in ``label`` (or None)."""
    from nposts_sim.rig.excitations import matrix_runs
    low = label.lower()
    hits = [r for r in matrix_runs() if r.name in low]
    return max(hits, key=lambda r: len(r.name)) if hits else None


def dominant_frequency(t, z):
    """(f_hz, power_fraction) of the summed post power spectra (mean removed, Hann, 8x pad)."""
    t = np.asarray(t, float)
    z = np.asarray(z, float)
    z = np.where(np.isfinite(z), z, 0.0)
    if t.size < 8:
        return float("nan"), 0.0
    dt = float(np.median(np.diff(t)))
    x = (z - z.mean(axis=0)) * np.hanning(t.size)[:, None]
    nfft = 1 << int(math.ceil(math.log2(t.size * 8)))
    P = (np.abs(np.fft.rfft(x, nfft, axis=0)) ** 2).sum(axis=1)
    f = np.fft.rfftfreq(nfft, dt)
    P[0] = 0.0
    if not P.sum() > 0:
        return float("nan"), 0.0
    k = int(np.argmax(P))
    fk = float(f[k])
    band = np.abs(f - fk) <= max(0.15 * fk, 2.0 / (t[-1] - t[0]))
    return fk, float(P[band].sum() / P.sum())


def infer_analysis(label, t_rel, post_z, run=None) -> dict:
    """Keyword arguments for compare_arms (+ 'source', 'run') for a record starting at 0."""
    from nposts_sim.rig.excitations import run_by_name
    span = float(t_rel[-1] - t_rel[0])
    spec, source = None, None
    if run:
        spec, source = run_by_name(run), "--run"
    else:
        spec = run_from_name(label)
        source = "bag name" if spec is not None else None
    if spec is not None:
        excerpt = span < 0.9 * spec.duration_s
        if spec.is_harmonic:
            if excerpt:
                return dict(kind="harmonic", frequency_hz=spec.freq_hz, t_start=0.0,
                            duration_s=span, ramp_s=0.0, run=spec.name,
                            source=f"{source} (excerpt of {spec.duration_s:g} s run: whole record)")
            return dict(kind="harmonic", frequency_hz=spec.freq_hz, t_start=0.0,
                        duration_s=spec.duration_s, ramp_s=spec.env_ramp_s, run=spec.name,
                        source=source)
        return dict(kind="ramp", frequency_hz=None, run=spec.name, source=source)
    f, frac = dominant_frequency(t_rel, post_z)
    if math.isfinite(f) and frac >= 0.5 and f * span >= 2.0:
        ramp = 3.0 if span >= 12.0 else 0.0
        return dict(kind="harmonic", frequency_hz=round(f, 3), t_start=0.0, duration_s=span,
                    ramp_s=ramp, run=None,
                    source=f"dominant post frequency ({frac:.0%} of the power)")
    return dict(kind="ramp", frequency_hz=None, run=None,
                source="post motion (no dominant frequency: analysed as a ramp)")


# --------------------------------------------------------------------------- drive
class SplineMotion:
    """Cubic spline through recorded post samples; holds the end values outside."""

    def __init__(self, t, z):
        from scipy.interpolate import CubicSpline
        t = np.asarray(t, float)
        z = np.asarray(z, float)
        bad = ~np.isfinite(z)
        if bad.any():   # masked samples: linear fill per post
            z = z.copy()
            for j in np.flatnonzero(bad.any(axis=0)):
                ok = ~bad[:, j]
                if not ok.any():
                    raise InputError(f"post {j}: no finite sample to drive the model with")
                z[~ok, j] = np.interp(t[~ok], t[ok], z[ok, j])
        self.t0, self.t1 = float(t[0]), float(t[-1])
        self.spl = CubicSpline(t, z, axis=0)
        self.d1, self.d2 = self.spl.derivative(1), self.spl.derivative(2)

    def __call__(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        tc = np.clip(t, self.t0, self.t1)
        inside = ((t >= self.t0) & (t <= self.t1))[:, None]
        return (self.spl(tc), np.where(inside, self.d1(tc), 0.0),
                np.where(inside, self.d2(tc), 0.0))


def _drive_stream(rec, drive, notes):
    order = ("post_cmd", "posts") if drive == "commands" else ("posts", "post_cmd")
    names = {"post_cmd": "commands (/rig/post_commands)",
             "posts": "measured post displacements (/rig/post_states)"}
    for i, key in enumerate(order):
        s = getattr(rec, key)
        if s is not None and s.t.size >= 2:
            if i:
                notes.append(f"--drive {drive}: the bag has no usable {names[order[0]]}; "
                             f"driving with the {names[key]} instead")
            return key, s
    raise InputError(f"bag {rec.path}: no post motion to drive the model with (neither "
                     "/rig/post_commands nor /rig/post_states; a foreign bag needs --mapping)")


def replay(bag, scene=None, drive="commands", mapping=None, run=None, session=None,
           analysis=None, rate_hz=None, progress=None, stages=None, clamp=False):
    """Replay ``bag`` through the model. Returns a dict: report (compare_arms), t (measured
    times, relative), measured, simulated (on t), meta, notes, rtf. ``analysis`` overrides the
    inferred compare_arms keywords. The drive is checked against the post envelope from the
    settled state on (refused, or with ``clamp`` shaped into it with a note). The rig (the
    bag's joints, the posts, the report's arms) is the scene's (``session``'s when given);
    ``rate_hz``: the simulation's sampling, default the scene's rig's."""
    from nposts_sim.compare.metrics import compare_arms
    from nposts_sim.io.bags import read_rig_bag
    from nposts_sim.rig.files import DEFAULT_SCENE, scene_layout
    from nposts_sim.scene import load_scene
    if drive not in DRIVES:
        raise InputError(f"--drive must be one of {DRIVES}, got {drive!r}")
    if session is None:
        scene = scene if isinstance(scene, dict) and scene.get("_parsed") else \
            load_scene(scene or DEFAULT_SCENE)
    lay = session.layout if session is not None else scene_layout(scene)
    from nposts_sim.compare.metrics import comparison_unit
    comparison_unit(lay)                    # a vehicle it cannot compare: before simulating
    rate_hz = lay.sample_rate_hz if rate_hz is None else rate_hz
    rec = read_rig_bag(bag, mapping, layout=lay)
    notes = list(rec.warnings)
    meas = rec.lab_arms
    if meas is None or meas.t.size < 2:
        extra = (" (it has /vehicle/road_arm_states: a simulated bag, nothing measured to "
                 "compare with)" if rec.arms is not None else "")
        raise InputError(f"bag {bag}: no measured road-arm angles (/lab/road_arm_states, or the "
                         f"mapping's lab_arms stream){extra}; topics in the bag: "
                         + (", ".join(sorted(rec.topics)) or "none"))
    key, src = _drive_stream(rec, drive, notes)
    t_ref = float(src.t[0])
    td = src.t - t_ref
    z = src.position
    if np.nanmax(np.abs(z[0])) > 1e-3:
        notes.append(f"the post motion starts {np.nanmax(np.abs(z[0])) * 1e3:.1f} mm away from "
                     "mid-stroke; the model starts from the settled rest state there")
    if analysis is None:
        analysis = infer_analysis(_bag_label(bag), td, z, run)
    analysis = dict(analysis)
    source = analysis.pop("source", "given")
    run_name = analysis.pop("run", None)
    t_end = float(td[-1])
    if t_end > MAX_DRIVE_S:
        raise InputError(f"bag {bag}: the {key} stream spans {t_end:.6g} s, longer than the "
                         f"limit of {MAX_DRIVE_S:g} s (docs/limits.md)")
    from nposts_sim.rig.runner import checked_drive
    motion, note = checked_drive(SplineMotion(td, z), t_end, rate_hz,
                                 f"bag {bag}: the drive ({key})", clamp, measured=key == "posts",
                                 layout=lay)
    if note:
        notes.append(note)
    if session is None:
        from nposts_sim.rig.session import RigSession
        session = RigSession(scene, sample_rate_hz=rate_hz, stages=stages)
    from nposts_sim.rig.runner import run_driven
    session.reset()
    s0 = session.sample()
    t0 = time.perf_counter()
    res = run_driven(session, motion, t_end, rate_hz, progress=progress)
    wall = time.perf_counter() - t0
    t_sim = np.concatenate([[0.0], res.t])
    th_sim = np.concatenate([s0.arm_angle[None], session.series(res)[..., 0]])
    tm = meas.t - t_ref
    report = compare_arms(tm, meas.position, t_sim, th_sim, layout=lay, **analysis)
    sel = (tm >= report["analysis"]["overlap_s"][0] - 1e-12) & \
          (tm <= report["analysis"]["overlap_s"][1] + 1e-12)
    t_al = tm[sel]
    sim_al = np.column_stack([np.interp(t_al, t_sim, th_sim[:, j]) for j in range(th_sim.shape[1])])
    report["notes"] = list(report.get("notes", [])) + notes
    report["analysis"]["source"] = source
    meta = {"bag": str(bag), "scene": session.sim.spec.get("name"), "drive": f"{drive} ({key})",
            "run": run_name or "n/a", "excitation from": source,
            "sim time (s)": round(t_end, 4), "wall time (s)": round(wall, 3),
            "RTF": round(t_end / wall, 3) if wall > 0 else None,
            "time origin": f"first {key} sample, {t_ref:.9f} s"}
    return {"report": report, "t": t_al, "measured": meas.position[sel], "simulated": sim_al,
            "meta": meta, "rtf": t_end / wall if wall > 0 else float("nan"),
            "analysis": analysis, "layout": lay}


def print_overall(report, meta, out=None):
    out = out or sys.stdout
    from nposts_sim.compare.metrics import metric_keys
    print(f"replay of {meta['bag']} on {meta['scene']} (drive: {meta['drive']}, "
          f"excitation from {meta['excitation from']}), RTF {meta['RTF']}", file=out)
    for k in metric_keys(report["analysis"].get("unit", "deg")):
        v = report["overall"][k]
        print(f"  {k:>26}: {v:.4f}" if v is not None and math.isfinite(v)
              else f"  {k:>26}: n/a", file=out)
    lr = report["left_right_asymmetry_pct"]
    print(f"  {'left_right_asymmetry_pct':>26}: measured {lr['measured']:.3f}, "
          f"model {lr['model']:.3f}", file=out)
    for n in report.get("notes", []):
        print(f"  note: {n}", file=out)


# --------------------------------------------------------------------------- CLI
def cmd_replay(a) -> int:
    from nposts_sim.cli import in_place
    from nposts_sim.compare.report import write_report
    got = {}

    def work(stage):
        from nposts_sim.cli import _progress, stages
        r = replay(a.bag, scene=a.scene, drive=a.drive, mapping=a.mapping, run=a.run,
                   progress=_progress("replaying"), stages=stages(), clamp=a.clamp)
        got["files"] = write_report(stage, r["report"], r["t"], r["measured"], r["simulated"],
                                    meta=r["meta"], bag=not a.no_bag, layout=r["layout"])
        got["r"] = r
        return {"command": "replay", **r["meta"], "notes": r["report"].get("notes", [])}, "complete"
    try:
        in_place(a, work)
    except NpostsError:
        raise
    except OSError as err:
        raise InputError(f"replay: {err}") from err
    r = got["r"]
    print_overall(r["report"], r["meta"])
    names = {k: Path(a.out) / Path(v).name for k, v in got["files"].items()
             if isinstance(v, (str, Path))}
    print(f"  report: {names.get('json')}, {names.get('markdown')}")
    return 0


def add_parser(subparsers, name="replay", help=None):
    p = subparsers.add_parser(name, help=help, description=__doc__.split("\n\n")[0],
                              formatter_class=HelpFormatter)
    p.add_argument("bag", help="rosbag2 directory (or a bare .mcap / .db3 file)")
    p.add_argument("--scene", default=None, help="rig scene (default rig_default)")
    p.add_argument("--drive", choices=DRIVES, default="commands",
                   help="post motion from the commands or the measured post displacements")
    p.add_argument("--mapping", default=None, help="bag mapping file for a foreign bag")
    p.add_argument("--run", default=None, help="Table 1 run name (excitation for the metrics)")
    from nposts_sim.cli import add_out_options
    add_out_options(p, help="report directory (new, or an earlier run's with --overwrite)")
    p.add_argument("--no-bag", action="store_true", help="do not write the comparison bag")
    p.add_argument("--clamp", action="store_true",
                   help="shape a drive beyond the post envelope into it (noted in the report) "
                        "instead of refusing it")
    p.set_defaults(func=cmd_replay)
    return p
