"""A single wheel rolled back and forth on a flat pan: the mean fore-aft force it gets over a
cycle (docs/contact.md section 6).

The axle is prescribed: x = A sin(w t) (A 15 mm, 1 Hz: about the 70 mm shake's wheel travel
relative to the hull), sink d0 + B sin(w t + phase) (d0 10 mm, B 3 mm); the wheel spins
freely (I = 3.6 kg m^2, the data sheet's, spin integrated from the contact's moment). A load in
phase with the velocity stands for the damper's share of the load, a load in phase with the
position for the spring's. A fore-aft force that depends only on the load and the direction
of rolling would average to zero over a cycle whose load is in phase with the position (each
position is passed both ways under the same load). The probe: nposts_sim/rig/wheel_probe.py.
Default tread (points 144 x 4), contact data of the data sheet; the slip speed varied alone,
then the tread (point counts, strips) alone, and a constant load; then, on strips, the
time step, the contact's parameters and the motion, one at a time. One contact pass per step
(dt 1e-4 s), committing; mean over cycles 2-4. About 2 min.

    ./nposts.sh python benchmarks/bench_rectified_force.py
"""
import numpy as np

from _util import save

from nposts_sim.rig.wheel_probe import rolled_back_and_forth

PHASES = (("load in phase with the position", 0.0), ("load in phase with the velocity", np.pi / 2),
          ("load against the velocity", -np.pi / 2))


def run(v_s, phase=0.0, B=0.003, **kw):
    """(mean Fx, mean Fz, Fx p-p) of the probe (nposts_sim/rig/wheel_probe.py), N."""
    return rolled_back_and_forth(slip_speed=v_s, phase=phase, sink_amplitude=B, **kw)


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
    # one cause at a time on strips 144 x 4, the load in phase with the position
    from nposts_sim.rig.vehicle import data_sheet_contact
    from nposts_sim.core.contact import wheel_pan_parameters
    par = wheel_pan_parameters(**data_sheet_contact(), strips=True)
    base = dict(sink_amplitude=0.003, phase=0.0, tread="strips")
    for label, over in (("as is", {}), ("dt / 2", {"dt": 5e-5}), ("normal damping c_p = 0", {"c_p": 0.0}),
                        ("asperity spring k_a x 0.1", {"k_a": 0.1 * par["k_a"]}),
                        ("asperity spring k_a x 10", {"k_a": 10 * par["k_a"]}),
                        ("mu 0.3", {"mu": 0.3}), ("mu 1.2", {"mu": 1.2}),
                        ("travel A 7.5 mm", {"amplitude": 0.0075}),
                        ("sink variation B 1.5 mm", {"sink_amplitude": 0.0015}),
                        ("0.5 Hz", {"freq_hz": 0.5})):
        mfx = rolled_back_and_forth(**dict(base, **over))[0]
        rows.append({"tread": "strips 144x4", "load": "in phase with the position", "varied": label,
                     "mean_fx_N": mfx})
        print(f"strips 144 x 4, load in phase with the position, {label:26s}: mean Fx {mfx:+6.2f} N")
    save("rectified_force", rows)


if __name__ == "__main__":
    main()
