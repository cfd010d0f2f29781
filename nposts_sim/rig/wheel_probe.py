"""One data-sheet wheel on a flat pan, its axle prescribed: a probe of the contact's fore-aft
force (docs/contact.md section 6; benchmarks/bench_rectified_force.py and
test/core/contact/test_rectified.py).

The axle rolls back and forth, x = A sin(w t), with the sink d0 + B sin(w t + phase); the
wheel spins freely (spin integrated from the contact's moment about the axle with the data
sheet's spin inertia). One contact pass per step, committing. A fore-aft force that depended
only on the load and the rolling direction would average to zero over a cycle whose load is
in phase with the position: each position is passed both ways under the same load.
"""
import numpy as np

from nposts_sim.core.contact import (contact_pass, make_contact, plate, wheel_pan_parameters,
                                     wheel_points, wheel_tread)

from .vehicle import contact_defaults, data_sheet_contact, vehicle_data

KEYS = ("k_p", "c_p", "s_p", "mu", "k_a", "v_s", "d_max")


def wheel_master(tread, radius, width, n_circ, n_width):
    """The wheel's contact master: plain points or tread strips (core/contact/kernel.py)."""
    if tread == "strips":
        t = wheel_tread(radius, width, n_circ, n_width)
        return dict(body=0, points=t["points"], area=t["area"], shift=t["shift"], half=t["half"])
    p, a = wheel_points(radius, width, n_circ, n_width)
    return dict(body=0, points=p, area=a)


def rolled_back_and_forth(amplitude=0.015, freq_hz=1.0, sink=0.010, sink_amplitude=0.003,
                          phase=0.0, cycles=4, dt=1e-4, n_circ=144, n_width=4, tread="points",
                          slip_speed=None, **pair):
    """(mean Fx, mean Fz, Fx p-p) in N over cycles 2..cycles. slip_speed: the contact's
    Coulomb saturation speed (m/s; None: the data sheet's); pair: other contact parameters
    (KEYS) replaced, e.g. k_a=0.0."""
    data = data_sheet_contact()
    radius, width = data["radius"], data["width"]
    inertia = float(vehicle_data()["road_wheel"]["inertia_kgm2"][1])
    par = wheel_pan_parameters(**dict(data, n_circ=n_circ, n_width=n_width), strips=tread == "strips")
    pr = {k: par[k] for k in KEYS}
    pr.update(master=0, slave=0)
    pr["v_s"] = contact_defaults()["slip_speed"] if slip_speed is None else slip_speed
    unknown = set(pair) - set(KEYS)
    if unknown:
        raise ValueError(f"unknown contact parameters {sorted(unknown)} (known: {KEYS})")
    pr.update(pair)
    cm, cs = make_contact([wheel_master(tread, radius, width, n_circ, n_width)],
                          [dict(body=-1, surface=plate(0.3, 0, 0, 2.0, 1.0))], [pr])
    w = 2 * np.pi * freq_hz
    th, om = 0.0, amplitude * w / (radius - sink / 3)
    n = int(cycles / freq_hz / dt)
    fx, fz = np.zeros(n), np.zeros(n)
    F, T = np.zeros((1, 3)), np.zeros((1, 3))
    for k in range(n):
        t = k * dt
        x, xd = amplitude * np.sin(w * t), amplitude * w * np.cos(w * t)
        d = sink + sink_amplitude * np.sin(w * t + phase)
        dd = sink_amplitude * w * np.cos(w * t + phase)
        c, s = np.cos(th), np.sin(th)
        R = np.array([[[c, 0, s], [0, 1, 0], [-s, 0, c]]])
        F[:] = 0.0
        T[:] = 0.0
        contact_pass(cm, cs, np.array([[x, 0.0, radius - d]]), R, np.array([[xd, 0.0, -dd]]),
                     np.array([[0.0, om, 0.0]]), F, T, dt, True)
        om += T[0, 1] / inertia * dt
        th += om * dt
        fx[k], fz[k] = F[0, 0], F[0, 2]
    last = slice(int(1 / freq_hz / dt), n)
    return float(fx[last].mean()), float(fz[last].mean()), float(np.ptp(fx[last]))
