"""Run plots in the manner of the paper's Figures 13-20 (matplotlib, Agg, no pyplot state).

* :func:`plot_run` - top panel: the post inputs (mm) against time; below, a grid of road-arm
  angles (deg), one row per station, left column L1..L6, right column R1..R6 (the rig
  layout's posts, rig/layout.py), each with its rest
  angle drawn as a dashed line (default: the arm's angle at the first sample, i.e. the
  settled state at t = 0).
* :func:`plot_compare` - measured vs simulated road-arm angle per arm (Figures 14/16/18/20).

Inputs are SI (m, rad); conversion to mm / deg happens here. Figures are built with
``matplotlib.figure.Figure`` + the Agg canvas, so this is safe to call from any thread
(e.g. a ROS node) and never opens a window.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from nposts_sim.errors import InputError



def _figure(figsize):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _arr(name, a, n, layout):
    a = np.asarray(a, dtype=float)
    m = layout.n_posts
    if a.ndim != 2 or a.shape[1] != m or (n is not None and a.shape[0] != n):
        want = f"({n}, {m})" if n is not None else f"(n, {m})"
        raise InputError(f"plot: {name} must have shape {want}, got {a.shape}")
    return a


def _save(fig, path_png):
    path = Path(path_png)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, format="png")
    except OSError as exc:
        raise InputError(f"{path}: cannot write plot ({exc.strerror or exc})") from None
    return path


def _finish_arm_axes(axes, t, lay):
    strut = lay.is_strut
    for j, ax in enumerate(axes):
        ax.set_title(f"{'strut' if strut[j] else 'road arm'} {lay.post_order[j]}", fontsize=9,
                     loc="left")
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
        if lay.station[j] == lay.stations_per_side - 1:
            ax.set_xlabel("time (s)")
        else:
            ax.tick_params(labelbottom=False)
        if lay.side[j] == 0:
            ax.set_ylabel("travel (mm)" if strut[j] else "angle (deg)", fontsize=8)
    if len(t):
        axes[0].set_xlim(float(t[0]), float(t[-1]))


def plot_run(path_png, t, post_z, theta_rad, title, *, layout, rest_rad=None,
             figsize=(12.0, 15.0)) -> Path:
    """Input motion (mm) and the road-arm angles (deg; a strut station's travel, given in m,
    in mm) against time, written to a PNG.

    ``t`` (n,) s, ``post_z`` (n, n_posts) m, ``theta_rad`` (n, n_posts) rad. ``rest_rad``:
    scalar or (n_posts,) rest angle(s) to mark; default ``theta_rad[0]``. ``layout``: the rig
    (RigLayout: posts, stations, each station's suspension coordinate).
    """
    lay = layout
    n, ns = lay.n_posts, lay.stations_per_side
    t = np.asarray(t, dtype=float).reshape(-1)
    z = _arr("post_z", post_z, t.size, lay)
    th = _arr("theta_rad", theta_rad, t.size, lay)
    rest = lay.display(np.broadcast_to(th[0] if rest_rad is None else np.asarray(rest_rad, float),
                                       (n,)))[0]   # deg, a strut's travel (m) in mm
    fig = _figure(figsize)
    gs = fig.add_gridspec(1 + ns, 2, height_ratios=[1.4] + [1.0] * ns)
    ax0 = fig.add_subplot(gs[0, :])
    colors = [f"C{k % 10}" for k in lay.station]
    for j in range(n):
        ax0.plot(t, z[:, j] * 1e3, color=colors[j], lw=1.0, ls="-" if lay.side[j] == 0 else "--",
                 label=lay.post_order[j])
    ax0.set_ylabel("post input (mm)")
    ax0.set_xlabel("time (s)")
    ax0.set_title("input motion (solid: left, dashed: right)", fontsize=9, loc="left")
    ax0.grid(True, alpha=0.3)
    ax0.legend(ncol=n, fontsize=7, loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False,
               handlelength=1.5, columnspacing=0.8)
    axes = [fig.add_subplot(gs[1 + int(lay.station[j]), int(lay.side[j])], sharex=ax0) for j in range(n)]
    deg, units = lay.display(th)
    for j, ax in enumerate(axes):
        ax.plot(t, deg[:, j], color="C0", lw=1.0)
        ax.axhline(rest[j], color="0.4", lw=0.8, ls="--", label=f"rest {rest[j]:.1f} {units[j]}")
        lo, hi = min(deg[:, j].min(initial=rest[j]), rest[j]), max(deg[:, j].max(initial=rest[j]), rest[j])
        pad = max(0.5, 0.1 * (hi - lo))
        ax.set_ylim(lo - pad, hi + pad)
        ax.legend(fontsize=7, loc="upper right", frameon=False)
    _finish_arm_axes(axes, t, lay)
    fig.suptitle(title)
    return _save(fig, path_png)


def plot_compare(path_png, t, measured, simulated, title, *, layout, t_sim=None,
                 labels=("experiment", "simulation"), figsize=(12.0, 13.0)) -> Path:
    """Measured vs simulated suspension coordinate per station, one row per station (L left,
    R right): road-arm angles in deg, a strut's travel in mm.

    ``measured`` (n, n_posts) SI (rad; m for a strut) on ``t`` (n,) s; ``simulated``
    (m, n_posts) on ``t_sim`` (default ``t``); ``layout``: the rig (RigLayout).
    """
    lay = layout
    t = np.asarray(t, dtype=float).reshape(-1)
    ts = t if t_sim is None else np.asarray(t_sim, dtype=float).reshape(-1)
    me = lay.display(_arr("measured", measured, t.size, lay))[0]
    si = lay.display(_arr("simulated", simulated, ts.size, lay))[0]
    fig = _figure(figsize)
    gs = fig.add_gridspec(lay.stations_per_side, 2)
    first = fig.add_subplot(gs[int(lay.station[0]), int(lay.side[0])])
    axes = [first] + [None] * (lay.n_posts - 1)
    for j in range(1, lay.n_posts):
        axes[j] = fig.add_subplot(gs[int(lay.station[j]), int(lay.side[j])], sharex=first)
    for j, ax in enumerate(axes):
        ax.plot(t, me[:, j], color="k", lw=1.0, label=labels[0])
        ax.plot(ts, si[:, j], color="C3", lw=1.0, ls="--", label=labels[1])
        if j == 0:
            ax.legend(fontsize=8, loc="upper right", frameon=False)
    _finish_arm_axes(axes, t if t.size else ts, lay)
    fig.suptitle(title)
    return _save(fig, path_png)


MAX_SCENE_CURVES = 8   # bodies / rotational elements drawn per panel (the most moving ones)


def plot_scene(path_png, res, title, figsize=(11.0, 10.0)) -> Path:
    """Any scene's recording (a simulator Result): the moving bodies' positions (m), the
    rotational elements' angles (deg) if the scene has any, and the energy terms with the
    energy ratio. Up to MAX_SCENE_CURVES curves a panel, the ones that move most."""
    t = np.asarray(res.t)
    has_rs = bool(res.rs_names)
    fig = _figure(figsize)
    axes = fig.subplots(3 if has_rs else 2, 1, sharex=True)
    fig.suptitle(title)
    ax = axes[0]
    span = np.ptp(res.x, axis=0).max(axis=1) if len(t) else np.zeros(len(res.body_names))
    for i in np.argsort(-span)[:MAX_SCENE_CURVES]:
        for q, style in zip(range(3), ("-", "--", ":")):
            if np.ptp(res.x[:, i, q]) > 1e-9 or q == 2:
                ax.plot(t, res.x[:, i, q], style, lw=1.0, label=f"{res.body_names[i]} {'xyz'[q]}")
    ax.set_ylabel("position (m)")
    ax.legend(fontsize=7, ncol=3, loc="upper right")
    if has_rs:
        ax = axes[1]
        ang = np.degrees(res.rs[:, :, 0])
        for j in np.argsort(-np.ptp(ang, axis=0))[:MAX_SCENE_CURVES]:
            ax.plot(t, ang[:, j], lw=1.0, label=res.rs_names[j])
        ax.set_ylabel("angle (deg)")
        ax.legend(fontsize=7, ncol=3, loc="upper right")
    ax = axes[-1]
    for name, e in res.energy.items():
        ax.plot(t, e, lw=1.0, label=f"{name} (J)")
    ax.set_ylabel("energy (J)")
    ax.legend(fontsize=7, ncol=3, loc="upper left")
    ax2 = ax.twinx()
    ax2.plot(t, res.energy_ratio, "k:", lw=1.0)
    ax2.set_ylabel("energy ratio (-), dotted")
    for a in axes:
        a.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    if len(t):
        axes[-1].set_xlim(float(t[0]), float(t[-1]))
    return _save(fig, path_png)
