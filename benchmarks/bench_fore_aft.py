"""The vehicle's fore-aft motion on the rig: the settled state's net contact force, and whether
the settle's length decides the 70 mm 1.0 Hz shake's stop contacts (docs/contact.md section 6).

For each settle length (the default MAX_TIME_S of velocity resets, and a long one; settled afresh,
the cache neither read nor written): the net fore-aft contact force on the vehicle at rest (velocities zeroed, one
contact pass, nothing committed), the centre of mass's fore-aft velocity after the settle, then
shake_70mm_1.0hz (9 s, 3 s ramps, the rig tests' input): the centre of mass's creep up to the
first stop contact, the time of that contact, the hull's surge p-p in the steady 3-6 s, and the
stop-contact samples of the stop stations. A last run repeats the first settle length with each
pan moved under its wheel's settled position (`rig: {wheels: {pan_offset_m}}` = minus the
offsets the first run settled at), nothing else changed. About 3 min here.

    ./nposts.sh python benchmarks/bench_fore_aft.py [--settle 6,40]
"""
import argparse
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


def one(settle_s, scene=None):
    import nposts_sim.rig.settle as settle
    from nposts_sim.rig.excitations import run_by_name
    from nposts_sim.rig.runner import simulate
    from nposts_sim.rig.session import RigSession
    old = settle.MAX_TIME_S
    settle.MAX_TIME_S = settle_s
    try:
        sess = RigSession(scene, use_cache=False)     # settled here, not read from (or written to) the cache
    finally:
        settle.MAX_TIME_S = old
    fx, vcom, keep, m = at_rest(sess)
    res = simulate(sess, run_by_name("shake_70mm_1.0hz")._replace(duration_s=9.0))
    com = (res.x[:, keep, 0] * m).sum(axis=1) / m.sum()
    stops = res.contacts[:, :12, 1] > 0
    first = np.nonzero(stops.any(axis=1))[0]
    k = int(first[0]) if len(first) else len(res.t) - 1
    steady = (res.t > 3.0) & (res.t < 6.0)
    hull = res.x[:, res.body_names.index("hull"), 0]
    return {"settle_s": settle_s, "centred": scene is not None,
            "wheel_offset_in_pan_mm": (wheel_offsets(sess) * 1e3).round(2).tolist(), "net_contact_fx_at_rest_N": fx, "com_vx_after_settle_mps": vcom,
            "first_stop_contact_s": float(res.t[k]) if len(first) else None,
            "com_creep_to_first_contact_mm": float((com[k] - com[0]) * 1e3),
            "hull_surge_pp_steady_mm": float(np.ptp(hull[steady]) * 1e3),
            "stop_contact_samples": stops.sum(axis=0)[[0, 2, 3, 5, 6, 8, 9, 11]].astype(int).tolist()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--settle", default="6,40", help="settle lengths in s (velocity resets); a "
                    "last run repeats the first with each pan centred under its settled wheel")
    a = ap.parse_args()
    rows = []
    lengths = [float(v) for v in a.settle.split(",")]
    for s in lengths + [lengths[0]]:
        scene = None
        if len(rows) == len(lengths):   # last: the pans centred under the first run's settled wheels
            scene = {"name": "rig_centred", "rig": {"variant": "contact", "wheels": {
                "pan_offset_m": [-v * 1e-3 for v in rows[0]["wheel_offset_in_pan_mm"]]}}}
        r = one(s, scene)
        rows.append(r)
        print(f"settle {s:4.0f} s{' pans centred' if scene else ''}: wheels "
              f"{min(r['wheel_offset_in_pan_mm']):+.1f}..{max(r['wheel_offset_in_pan_mm']):+.1f} mm from "
              f"the pan centres, net Fx at rest {r['net_contact_fx_at_rest_N']:+7.1f} N, CoM vx "
              f"{r['com_vx_after_settle_mps']:+.2e} m/s; shake_70mm_1.0hz: first stop contact at "
              f"{r['first_stop_contact_s']} s after {r['com_creep_to_first_contact_mm']:+.1f} mm of CoM "
              f"creep, surge p-p {r['hull_surge_pp_steady_mm']:.1f} mm, stop samples "
              f"{r['stop_contact_samples']}")
    save("fore_aft", rows)


if __name__ == "__main__":
    main()
