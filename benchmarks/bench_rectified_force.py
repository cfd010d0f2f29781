"""A single wheel rolled back and forth on a flat pan: the mean fore-aft force it gets over a
cycle (docs/contact.md section 6).

The axle is prescribed: x = A sin(w t) (A 15 mm, 1 Hz: about the 70 mm shake's wheel travel
relative to the hull), sink d0 + B sin(w t + phase) (d0 10 mm, B 3 mm); the wheel spins
freely (I = 3.6 kg m^2, the data sheet's, spin integrated from the contact's moment). A load in
phase with the velocity stands for the damper's share of the load, a load in phase with the
position for the spring's. A fore-aft force that depends only on the load and the direction
of rolling would average to zero over a cycle whose load is in phase with the position (each
position is passed both ways under the same load). Default tread (points 144 x 4), contact data of
the data sheet; the slip speed varied alone, then the tread (point counts, strips) alone, and a constant load. One contact pass per step (dt 1e-4 s), committing;
mean over cycles 2-4. About 1 min.

    ./nposts.sh python benchmarks/bench_rectified_force.py
"""
import sys
from pathlib import Path

import numpy as np

from _util import save

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test" / "core" / "contact"))
from conftest import DATA  # noqa: E402  (the data sheet's contact values, as the contact tests take them)

from nposts_sim.core.contact import (contact_pass, make_contact, plate, wheel_pan_parameters,  # noqa: E402
                                     wheel_points, wheel_tread)

KEYS = ("k_p", "c_p", "s_p", "mu", "k_a", "v_s", "d_max")
R0, W0 = DATA["radius"], DATA["width"]
PHASES = (("load in phase with the position", 0.0), ("load in phase with the velocity", np.pi / 2),
          ("load against the velocity", -np.pi / 2))


def master(tread, n_circ, n_width):
    """The wheel's contact master: plain points or tread strips (core/contact/kernel.py)."""
    if tread == "strips":
        t = wheel_tread(R0, W0, n_circ, n_width)
        return dict(body=0, points=t["points"], area=t["area"], shift=t["shift"], half=t["half"])
    p, a = wheel_points(R0, W0, n_circ, n_width)
    return dict(body=0, points=p, area=a)


def run(v_s, A=0.015, f=1.0, d0=0.010, B=0.003, phase=0.0, cycles=4, dt=1e-4, n_circ=144, n_width=4,
        tread="points"):
    """(mean Fx, mean Fz, Fx p-p) over cycles 2..cycles, N."""
    par = wheel_pan_parameters(**dict(DATA, n_circ=n_circ, n_width=n_width), strips=tread == "strips")
    pr = {k: par[k] for k in KEYS}
    pr.update(master=0, slave=0, v_s=v_s)
    cm, cs = make_contact([master(tread, n_circ, n_width)],
                          [dict(body=-1, surface=plate(0.3, 0, 0, 2.0, 1.0))], [pr])
    w = 2 * np.pi * f
    inertia = 3.6
    th, om = 0.0, A * w / (R0 - d0 / 3)
    n = int(cycles / f / dt)
    fx, fz = np.zeros(n), np.zeros(n)
    for k in range(n):
        t = k * dt
        x, xd = A * np.sin(w * t), A * w * np.cos(w * t)
        d, dd = d0 + B * np.sin(w * t + phase), B * w * np.cos(w * t + phase)
        c, s = np.cos(th), np.sin(th)
        R = np.array([[[c, 0, s], [0, 1, 0], [-s, 0, c]]])
        F, T = np.zeros((1, 3)), np.zeros((1, 3))
        contact_pass(cm, cs, np.array([[x, 0.0, R0 - d]]), R, np.array([[xd, 0.0, -dd]]),
                     np.array([[0.0, om, 0.0]]), F, T, dt, True)
        om += T[0, 1] / inertia * dt
        th += om * dt
        fx[k], fz[k] = F[0, 0], F[0, 2]
    last = slice(int(1 / f / dt), n)
    return float(fx[last].mean()), float(fz[last].mean()), float(np.ptp(fx[last]))


def main():
    rows = []
    for v_s in (0.05, 0.5, 5.0):
        for label, phase in PHASES:
            mfx, mfz, pfx = run(v_s, phase=phase)
            rows.append({"slip_speed_mps": v_s, "load": label, "mean_fx_N": mfx, "mean_fz_N": mfz,
                         "fx_pp_N": pfx})
            print(f"slip speed {v_s:4.2f} m/s, {label:32s}: mean Fx {mfx:+6.2f} N "
                  f"(mean load {mfz:.0f} N, Fx p-p {pfx:.0f} N)")
    for tread, n_circ, n_width in (("points", 144, 4), ("points", 576, 4), ("strips", 144, 4)):
        mfx = run(0.5, B=0.0, n_circ=n_circ, n_width=n_width, tread=tread)[0]
        rows.append({"slip_speed_mps": 0.5, "tread": f"{tread} {n_circ}x{n_width}", "load": "constant",
                     "mean_fx_N": mfx})
        print(f"{tread} {n_circ} x {n_width}, slip speed 0.5 m/s, constant load: mean Fx {mfx:+6.2f} N")
    for tread, n_circ, n_width in (("points", 72, 3), ("points", 288, 2), ("points", 576, 4),
                                   ("strips", 144, 4)):
        for label, phase in PHASES[:2]:
            mfx, mfz, pfx = run(0.5, phase=phase, n_circ=n_circ, n_width=n_width, tread=tread)
            rows.append({"slip_speed_mps": 0.5, "tread": f"{tread} {n_circ}x{n_width}", "load": label,
                         "mean_fx_N": mfx, "mean_fz_N": mfz, "fx_pp_N": pfx})
            print(f"{tread} {n_circ} x {n_width}, slip speed 0.5 m/s, {label:32s}: mean Fx {mfx:+6.2f} N "
                  f"(Fx p-p {pfx:.0f} N)")
    save("rectified_force", rows)


if __name__ == "__main__":
    main()
