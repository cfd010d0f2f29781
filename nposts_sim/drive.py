"""Prescribed motion time functions: s(t), s'(t), s''(t) for each driven body (numpy)."""
import numpy as np


def smoothstep5(u):
    """C2 rise 0 -> 1 on u in [0, 1]: (S, dS/du, d2S/du2) of 10u^3 - 15u^4 + 6u^5."""
    u = np.clip(u, 0.0, 1.0)
    return (u ** 3 * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) ** 2,
            60 * u * (1 - u) * (1 - 2 * u))


def motion_values(motion, t):
    """(s, sd, sdd) arrays of one prescribed motion spec at times t."""
    kind = motion["type"]
    z = np.zeros_like(t)
    if kind == "fixed":
        return z, z.copy(), z.copy()
    if kind == "harmonic":
        w = 2 * np.pi * motion["frequency"]
        a, ph = motion["amplitude"], motion["phase"]
        return (a * (np.sin(w * t + ph) - np.sin(ph)), a * w * np.cos(w * t + ph),
                -a * w * w * np.sin(w * t + ph))
    if kind == "ramp":
        h, T = motion["height"], motion["rise"]
        S, dS, d2S = smoothstep5((t - motion["start"]) / T)
        return h * S, h * dS / T, h * d2S / T ** 2
    if kind == "table":
        tt, ss = motion["t"], motion["s"]
        s = np.interp(t, tt, ss)
        slope = np.diff(ss) / np.diff(tt)
        i = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, len(slope) - 1)
        inside = (t >= tt[0]) & (t <= tt[-1])
        return s, np.where(inside, slope[i], 0.0), z
    raise ValueError(f"motion type {kind!r} needs an external drive")


def scene_drive(motions):
    """drive(t) -> (n, npr, 3) for the scene's own motions (external ones must be given)."""
    ext = [i for i, m in enumerate(motions) if m["type"] == "external"]

    def drive(t, external=None):
        out = np.zeros((len(t), len(motions), 3))
        for i, m in enumerate(motions):
            if m["type"] != "external":
                out[:, i, 0], out[:, i, 1], out[:, i, 2] = motion_values(m, t)
        if ext:
            if external is None:
                raise ValueError("the scene has external prescribed motions but no drive was given")
            out[:, ext, :] = external(t)
        return out

    drive.external = ext
    return drive
