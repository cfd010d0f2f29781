"""Servo-hydraulic posts: cost per step with and without the hydraulics (rig_default vs
rig_hydraulic, posts held, JIT excluded), the time-step figures, and the tracking error
against frequency with the vehicle on the posts (shake, every post in phase).

    ./nposts.sh python benchmarks/bench_hydraulics.py [--quick]
Figures are printed (and saved to results/bench_hydraulics.json), never asserted.
"""
import argparse

import numpy as np

from _util import save, step_cost_us


SCENES = {"rig_default": "rig_default", "rig_hydraulic": "rig_hydraulic",
          # no contact: a cheap baseline on which the hydraulics' own cost shows
          "rig_bolted": "rig_bolted",
          "rig_bolted_hydraulic": {"name": "rig_bolted_hydraulic",
                                   "rig": {"variant": "bolted", "posts": "hydraulic"}}}


def cost_per_step(n_steps, repeats):
    from nposts_sim.rig.session import RigSession
    out = {}
    for scene, src in SCENES.items():
        sess = RigSession(src)
        us, samples = step_cost_us(sess.sim, n_steps, repeats)
        b = sess.sim.built
        row = {"us_per_step": us, "samples_us": samples, "dt_s": sess.dt,
               "dt_limit_s": b.dt_limit, "dt_element": b.dt_element, "dt_body": b.dt_body}
        if sess.hydraulic:
            info = b.extra["hydraulics_info"]
            row.update(substeps=info["substeps"], substep_s=info["substep_s"],
                       substep_max_s=info["substep_max_s"], substep_term=info["substep_term"])
        out[scene] = row
        extra = (f", {row['substeps']} hydraulic substeps of {row['substep_s']:.3g} s "
                 f"(max {row['substep_max_s']:.3g} s: {row['substep_term']})") if sess.hydraulic else ""
        print(f"  {scene:14s} {us:7.1f} us/step at dt {sess.dt:.4g} s (stable estimate "
              f"{b.dt_limit:.4g} s, {b.dt_element} on {b.dt_body}){extra}")
    for base in ("rig_default", "rig_bolted"):
        hyd = "rig_hydraulic" if base == "rig_default" else "rig_bolted_hydraulic"
        d = out[hyd]["us_per_step"] - out[base]["us_per_step"]
        print(f"  hydraulics on {base}: {d:+.1f} us/step (x{out[hyd]['us_per_step'] / out[base]['us_per_step']:.3f}); "
              f"the machine's run-to-run spread is ~10 %")
    return out


def tracking(cases):
    from nposts_sim.rig.servo_tracking import shake_tracking
    from nposts_sim.rig.session import RigSession
    sess = RigSession("rig_hydraulic")
    rows = []
    for amp, f in cases:
        err, dp = shake_tracking(sess, amp, f)
        rms = float(np.sqrt(np.mean(err ** 2)))
        w = 2 * np.pi * f
        inside = amp * w <= 1.0 and amp * w * w <= 30.0      # post envelope 1 m/s, 30 m/s^2
        row = {"amplitude_m": amp, "frequency_hz": f, "rms_error_m": rms, "in_envelope": inside,
               "peak_error_m": float(np.max(np.abs(err))), "rms_error_rel": rms / (amp / np.sqrt(2)),
               "delta_p_range_Pa": [float(np.min(dp)), float(np.max(dp))],
               "state": sess.hydraulics_state()["state"]}
        rows.append(row)
        print(f"  shake {amp * 1e3:4.0f} mm {f:4.1f} Hz: RMS error {rms * 1e3:7.3f} mm "
              f"({100 * row['rms_error_rel']:5.2f} % of the RMS command), peak "
              f"{row['peak_error_m'] * 1e3:6.2f} mm, delta-P {row['delta_p_range_Pa'][0] / 1e6:5.2f}"
              f"..{row['delta_p_range_Pa'][1] / 1e6:5.2f} MPa, {row['state']}"
              + ("" if inside else "  (beyond the post envelope: valve saturates)"))
    return rows


def linear_figures():
    from nposts_sim.rig import hydraulic_linear as L
    from nposts_sim.scene import load_scene
    from nposts_sim.scene.hydraulics import actuator_row, oil_column_hz
    from nposts_sim.core import hydraulics as H
    spec = load_scene("rig_hydraulic")
    a, st = spec["hydraulics"]["actuators"][0], spec["hydraulics"]["station"]
    out = {}
    load = (25000.0 + 12 * 145.26) * 9.81 / 12
    for name, extra in (("post + piston", 0.0), ("+ wheel and arm (145 kg)", 145.26),
                        ("+ rigid vehicle share (2228 kg)", 2228.0)):
        row = actuator_row(a, st, 150.0 + extra, -9.81)
        fl = -150.0 * 9.81 - load
        f_oil, _ = oil_column_hz(row)
        nff = row.copy()
        nff[H.HP_KFF] = 0.0
        bw = L.bandwidth_hz(nff, st["supply_pressure_Pa"], st["return_pressure_Pa"], fl)
        bw_ff = L.bandwidth_hz(row, st["supply_pressure_Pa"], st["return_pressure_Pa"], fl)
        out[name] = {"oil_column_hz": f_oil, "loop_bandwidth_hz": bw, "bandwidth_with_ff_hz": bw_ff}
        print(f"  {name:32s} oil column {f_oil:5.1f} Hz, loop -3 dB {bw:5.1f} Hz "
              f"(with feed-forward {bw_ff:5.1f} Hz)")
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer steps, fewer frequencies")
    a = ap.parse_args()
    print("linearised actuator (static wheel load, nominal supply):")
    lin = linear_figures()
    print("cost per step (posts held at the settled state):")
    cost = cost_per_step(500 if a.quick else 3000, 3 if a.quick else 7)
    print("tracking error, vehicle on the posts:")
    cases = [(0.035, f) for f in (0.5, 1.0, 2.0, 4.0)]
    if not a.quick:
        cases += [(0.035, 8.0)] + [(0.070, f) for f in (0.6, 1.0, 1.5)]
    track = tracking(cases)
    save("bench_hydraulics", {"linear": lin, "cost": cost, "tracking": track})


if __name__ == "__main__":
    main()
