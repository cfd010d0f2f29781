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

    def matrices(self, f: np.ndarray) -> np.ndarray:
        """G (nf, n_in, n_out) on the lines f (Hz)."""
        H = self.frf.at(f) * self.w[None, :, None]
        G = np.zeros((f.size, H.shape[2], H.shape[1]), complex)
        sel = (f >= self.f_lo) & (f <= self.f_hi) & (f <= self.frf.f[-1])
        if sel.any():
            U, s, Vh = np.linalg.svd(H[sel], full_matrices=False)
            smax = s[:, :1]
            lam = (self.beta * smax) ** 2
            sinv = np.where(smax > 0, s / np.maximum(s * s + lam, 1e-300), 0.0)
            G[sel] = np.einsum("fji,fj,fkj->fik", Vh.conj(), sinv, U.conj()) * self.w[None, None, :]
        return G

    def conditioning(self, f: np.ndarray) -> np.ndarray:
        """Condition number s_max / s_min of H per line (diagnostic)."""
        s = np.linalg.svd(self.frf.at(f) * self.w[None, :, None], compute_uv=False)
        return s[:, 0] / np.maximum(s[:, -1], 1e-300)

    def apply(self, e: np.ndarray, fs: float) -> np.ndarray:
        e = np.asarray(e, float)
        n = e.shape[0]
        if n not in self._cache:
            self._cache = {n: self.matrices(np.fft.rfftfreq(n, 1.0 / fs))}
        G = self._cache[n]
        E = np.fft.rfft(e, axis=0)
        return np.fft.irfft(np.einsum("fio,fo->fi", G, E), n=n, axis=0)
