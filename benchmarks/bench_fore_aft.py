"""The vehicle's fore-aft motion on the rig: the settled state's net contact force, and whether
the settle's length decides the 70 mm 1.0 Hz shake's stop contacts (docs/contact.md section 6).

For each settle length (the default MAX_TIME_S of velocity resets, and a long one; settled afresh,
the cache neither read nor written): the net fore-aft contact force on the vehicle at rest (velocities zeroed, one
contact pass, nothing committed), the centre of mass's fore-aft velocity after the settle, then
shake_70mm_1.0hz for 9 s (3 s ramps, the rig tests' input) and 15 s (the matrix's), and
shake_40mm_1.0hz for 15 s: the centre of mass's creep up to the first stop contact and at the
end, the time of that contact, the hull's fore-aft range and surge p-p in 3-6 s, and the
stop-contact samples of the stop stations. Each settle length is run as settled and again with
each pan moved under its wheel's settled position (`rig: {wheels: {pan_offset_m}}` = minus the
offsets it settled at), nothing else changed. Then the contact's slip speed (the Coulomb
element's saturation, config/vehicle.yaml `slip_speed_mps`) is varied alone, each with the
longest settle and centred. About 9 min here.

    ./nposts.sh python benchmarks/bench_fore_aft.py [--settle 6,40]
"""
import argparse
import re
import tempfile
from pathlib import Path
import numpy as np

from _util import save


def at_rest(sess):
    """(net fore-aft contact force N, centre-of-mass fore-aft velocity m/s) of the settled
    vehicle (posts excluded)."""
    from nposts_sim.core.contact import contact_pass
    sim = sess.sim
    sess.reset()
    st = sim.state
    keep = np.array([not n.startswith("post") for n in sim.built.body_names])
    m = sim.model.mass[keep]
    vcom = float((st.v[keep, 0] * m).sum() / m.sum())
    F = np.zeros_like(st.x)
    T = np.zeros_like(st.x)
    cs = type(sim.cs)(*[a.copy() for a in sim.cs])
    contact_pass(sim.cm, cs, st.x, st.R, np.zeros_like(st.v), np.zeros_like(st.w), F, T, sim.dt, False)
    return float(F[keep, 0].sum()), vcom, keep, m


def wheel_offsets(sess):
    """Each wheel's fore-aft position relative to its pan's centre at rest (m, layout order)."""
    sess.reset()
    st, names = sess.sim.state, sess.sim.built.body_names
    return np.array([st.x[names.index("wheel_" + p[len("post_"):]), 0] - st.x[names.index(p), 0]
                     for p in sess.post_names])


RUNS = (("shake_70mm_1.0hz", 9.0), ("shake_70mm_1.0hz", 15.0), ("shake_40mm_1.0hz", 15.0))
SLIP_RUNS = (("shake_40mm_1.0hz", 15.0), ("shake_70mm_1.0hz", 9.0))


def shake(sess, keep, m, name, duration):
    """Fore-aft figures of one run (3 s ramps; 9 s is the rig tests' length, 15 s the matrix's)."""
    from nposts_sim.rig.excitations import run_by_name
    from nposts_sim.rig.runner import simulate
    res = simulate(sess, run_by_name(name)._replace(duration_s=duration))
    com = (res.x[:, keep, 0] * m).sum(axis=1) / m.sum()
    lay = sess.layout                     # the wheel-pan pairs: the first n_posts contact rows
    stops = res.contacts[:, :lay.n_posts, 1] > 0
    stop_pans = [j for j, kind in enumerate(lay.pan_kind) if kind == "stops"]   # pans with stops
    first = np.nonzero(stops.any(axis=1))[0]
    k = int(first[0]) if len(first) else len(res.t) - 1
    steady = (res.t > 3.0) & (res.t < 6.0)
    hull = res.x[:, res.body_names.index("hull"), 0] - res.x[0, res.body_names.index("hull"), 0]
    return {"run": name, "duration_s": duration,
            "first_stop_contact_s": float(res.t[k]) if len(first) else None,
            "com_creep_to_first_contact_mm": float((com[k] - com[0]) * 1e3),
            "com_creep_at_end_mm": float((com[-1] - com[0]) * 1e3),
            "hull_x_range_mm": [float(hull.min() * 1e3), float(hull.max() * 1e3)],
            "hull_surge_pp_steady_mm": float(np.ptp(hull[steady]) * 1e3),
            "stop_contact_samples": stops.sum(axis=0)[stop_pans].astype(int).tolist()}


def one(settle_s, scene=None, runs=None):
    import nposts_sim.rig.settle as settle
    from nposts_sim.rig.session import RigSession
    old = settle.MAX_TIME_S
    settle.MAX_TIME_S = settle_s
    try:
        sess = RigSession(scene, use_cache=False)     # settled here, not read from (or written to) the cache
    finally:
        settle.MAX_TIME_S = old
    offsets = (wheel_offsets(sess) * 1e3).round(2).tolist()
    fx, vcom, keep, m = at_rest(sess)
    return {"settle_s": settle_s, "centred": scene is not None, "wheel_offset_in_pan_mm": offsets,
            "net_contact_fx_at_rest_N": fx, "com_vx_after_settle_mps": vcom,
            "runs": [shake(sess, keep, m, n, d) for n, d in (RUNS if runs is None else runs)]}


def centred(offsets_mm, rig=None):
    """The rig scene (default: the default rig) with each pan moved under its wheel's settled
    position."""
    return {"name": "rig_centred", "rig": dict(rig or {"variant": "contact"}, wheels={
        "pan_offset_m": [-v * 1e-3 for v in offsets_mm]})}


def vehicle_with_slip_speed(v_s, folder):
    """A copy of config/vehicle.yaml with only the contact's slip_speed_mps set to v_s."""
    src = Path(__file__).resolve().parents[1] / "config" / "vehicle.yaml"
    text, n = re.subn(r"(?m)^(  slip_speed_mps: )\S+", rf"\g<1>{v_s}", src.read_text())
    assert n == 1, "config/vehicle.yaml: contact slip_speed_mps not found"
    path = Path(folder) / f"vehicle_vs{v_s}.yaml"
    path.write_text(text)
    return str(path)


def slip_speed_rows(speeds, settle_s):
    """The contact's slip speed varied alone, each settled settle_s and centred on its pans."""
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for v_s in speeds:
            rig = {"variant": "contact", "vehicle": vehicle_with_slip_speed(v_s, folder)}
            first = one(settle_s, {"name": "rig_vs", "rig": rig}, runs=())
            r = one(settle_s, centred(first["wheel_offset_in_pan_mm"], rig), runs=SLIP_RUNS)
            r["slip_speed_mps"] = v_s
            rows.append(r)
            for q in r["runs"]:
                print(f"slip speed {v_s} m/s (settle {settle_s:.0f} s, pans centred): {q['run']} "
                      f"{q['duration_s']:.0f} s: first stop contact {q['first_stop_contact_s']} s, CoM "
                      f"{q['com_creep_to_first_contact_mm']:+.1f} mm by then, {q['com_creep_at_end_mm']:+.1f} mm "
                      f"at the end, stop samples per station {min(q['stop_contact_samples'])}-"
                      f"{max(q['stop_contact_samples'])}")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--settle", default="6,40", help="settle lengths in s (velocity resets); each "
                    "is run as settled, then with each pan centred under its settled wheel")
    ap.add_argument("--slip-speeds", default="0.05,0.5,5",
                    help="contact slip speeds (m/s) varied alone, with the longest settle, centred")
    a = ap.parse_args()
    rows = []
    for s in [float(v) for v in a.settle.split(",")]:
        plain = one(s)
        for r in (plain, one(s, centred(plain["wheel_offset_in_pan_mm"]))):
            rows.append(r)
            off = r["wheel_offset_in_pan_mm"]
            print(f"settle {s:4.0f} s{', pans centred' if r['centred'] else ''}: wheels "
                  f"{min(off):+.1f}..{max(off):+.1f} mm from the pan centres, net Fx at rest "
                  f"{r['net_contact_fx_at_rest_N']:+.1f} N, CoM vx {r['com_vx_after_settle_mps']:+.2e} m/s")
            for q in r["runs"]:
                st = q["stop_contact_samples"]
                print(f"    {q['run']} {q['duration_s']:.0f} s: first stop contact "
                      f"{q['first_stop_contact_s']} s (CoM {q['com_creep_to_first_contact_mm']:+.1f} mm), "
                      f"CoM at the end {q['com_creep_at_end_mm']:+.1f} mm, hull x "
                      f"{q['hull_x_range_mm'][0]:+.1f}..{q['hull_x_range_mm'][1]:+.1f} mm, surge p-p 3-6 s "
                      f"{q['hull_surge_pp_steady_mm']:.1f} mm, stop samples per station {min(st)}-{max(st)}")
    speeds = [float(v) for v in a.slip_speeds.split(",")] if a.slip_speeds else []
    lengths = [float(v) for v in a.settle.split(",")]
    save("fore_aft", {"settle": rows, "slip_speed": slip_speed_rows(speeds, max(lengths))})


if __name__ == "__main__":
    main()
