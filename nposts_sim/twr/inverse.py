"""Regularised inverse FRF, applied to whole records in the frequency domain.

Per frequency line: H = U S V^H (SVD), Tikhonov inverse
``G = V diag(s / (s^2 + (beta s_max)^2)) U^H`` with ``s_max`` that line's largest singular
value: directions weaker than ``beta`` times the strongest are attenuated instead of
amplified (the rig's arm angles barely respond to heave, pitch and roll of the whole
vehicle at low frequency: three near-null directions). ``G = 0`` outside [f_lo, f_hi].
Optional output weights w (n_out,) invert the weighted problem min |W (r - H u)|
(``G = (W H)^+ W``): used to balance channels of different size or unit.

``apply(e)`` maps a response-space record e (n, n_out) to a drive record (n, n_in): rfft
over the whole record, G on each line (H interpolated from the Welch grid onto the record's
grid), irfft. The record is treated as periodic; the caller pads it with rest so the
wrap-around is quiet.

``secant_update(du, dy)`` refines H on the record's grid from one pair of played drives and
measured responses (differences between two iterations): per line in band a rank-one
(good) Broyden update ``H <- H + (dY - H dU) dU^H / (dU^H dU)``, so that afterwards
``H dU = dY`` exactly on that line, H unchanged on directions orthogonal to dU; lines where
|dU| is below ``min_frac`` of its in-band maximum are skipped (there dY is mostly noise or
the nonlinear response to other lines). G is then recomputed from the updated H on the
updated lines. The channel weighting does not change the update: W is diagonal and
multiplies from the left, so the update of W H from (dU, W dY) is W times the update of H.
"""
from __future__ import annotations

import numpy as np

from .frf import FRF


class InverseFRF:
    def __init__(self, frf: FRF, f_lo: float, f_hi: float, beta: float = 0.05, weights=None):
        if not (0 <= f_lo < f_hi):
            raise ValueError(f"band must satisfy 0 <= f_lo < f_hi, got {f_lo}, {f_hi}")
        if beta < 0:
            raise ValueError(f"beta must be >= 0, got {beta}")
        self.frf, self.f_lo, self.f_hi, self.beta = frf, float(f_lo), float(f_hi), float(beta)
        n_out = frf.H.shape[1]
        self.w = np.ones(n_out) if weights is None else np.asarray(weights, float)
        self._cache = {}

    def _band(self, f: np.ndarray) -> np.ndarray:
        return (f >= self.f_lo) & (f <= self.f_hi) & (f <= self.frf.f[-1])

    def _invert(self, H: np.ndarray) -> np.ndarray:
        """Tikhonov inverse (nf, n_in, n_out) of unweighted H (nf, n_out, n_in), every line."""
        Hw = H * self.w[None, :, None]
        U, s, Vh = np.linalg.svd(Hw, full_matrices=False)
        smax = s[:, :1]
        lam = (self.beta * smax) ** 2
        sinv = np.where(smax > 0, s / np.maximum(s * s + lam, 1e-300), 0.0)
        return np.einsum("fji,fj,fkj->fik", Vh.conj(), sinv, U.conj()) * self.w[None, None, :]

    def matrices(self, f: np.ndarray, H: np.ndarray | None = None) -> np.ndarray:
        """G (nf, n_in, n_out) on the lines f (Hz), from H on those lines (default: the
        identified FRF interpolated onto f)."""
        H = self.frf.at(f) if H is None else H
        G = np.zeros((f.size, H.shape[2], H.shape[1]), complex)
        sel = self._band(f)
        if sel.any():
            G[sel] = self._invert(H[sel])
        return G

    def prepare(self, n: int, fs: float):
        """H and G on the grid of an n-sample record (cached; a new n starts again from the
        identified FRF). Returns (f, H, G)."""
        if n not in self._cache:
            f = np.fft.rfftfreq(n, 1.0 / fs)
            H = self.frf.at(f)
            self._cache = {n: (f, H, self.matrices(f, H))}
        return self._cache[n]

    def H_on_grid(self, n: int, fs: float) -> np.ndarray:
        """The (possibly updated) H (nf, n_out, n_in) the inverse uses on an n-sample record."""
        return self.prepare(n, fs)[1]

    def secant_update(self, du: np.ndarray, dy: np.ndarray, fs: float, min_frac: float = 0.02):
        """Rank-one Broyden update of H from drive / response differences du (n, n_in),
        dy (n, n_out) of whole records; returns the boolean mask of updated lines."""
        du = np.asarray(du, float)
        dy = np.asarray(dy, float)
        n = du.shape[0]
        f, H, G = self.prepare(n, fs)
        dU = np.fft.rfft(du, axis=0)
        dY = np.fft.rfft(dy, axis=0)
        nu2 = np.einsum("fi,fi->f", dU.conj(), dU).real
        sel = self._band(f)
        upd = np.zeros(f.size, bool)
        if not sel.any() or not nu2[sel].max() > 0:
            return upd
        upd = sel & (nu2 >= (min_frac ** 2) * nu2[sel].max())
        res = dY[upd] - np.einsum("foi,fi->fo", H[upd], dU[upd])
        H[upd] += np.einsum("fo,fi->foi", res, dU[upd].conj()) / nu2[upd][:, None, None]
        G[upd] = self._invert(H[upd])
        return upd

    def conditioning(self, f: np.ndarray) -> np.ndarray:
        """Condition number s_max / s_min of H per line (diagnostic)."""
        s = np.linalg.svd(self.frf.at(f) * self.w[None, :, None], compute_uv=False)
        return s[:, 0] / np.maximum(s[:, -1], 1e-300)

    def apply(self, e: np.ndarray, fs: float) -> np.ndarray:
        e = np.asarray(e, float)
        n = e.shape[0]
        G = self.prepare(n, fs)[2]
        E = np.fft.rfft(e, axis=0)
        return np.fft.irfft(np.einsum("fio,fo->fi", G, E), n=n, axis=0)
