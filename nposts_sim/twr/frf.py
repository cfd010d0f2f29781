"""MIMO FRF identification: the H1 estimator H(f) = Syu(f) Suu(f)^-1 by Welch averaging.

Welch: Hann-windowed segments of ``nperseg`` samples, 50 % overlap, one-sided spectra
(the common scaling cancels in H and in the coherence). Per frequency line f:
``Suu[i, j] = mean_s X_i conj(X_j)`` (inputs i, j), ``Syu[o, i] = mean_s Y_o conj(X_i)``,
``H = Syu Suu^-1`` (n_out, n_in), and the multiple coherence of output o,
``gamma2_o = H_o Suu H_o^H / Syy_oo`` in [0, 1]: 1 for a noiseless linear plant (up to
leakage), lower where the response holds noise or nonlinear distortion. Suu must be
invertible on every line used: that needs more averages than inputs (``min_averages``).
Below the lowest excited line (DC: the segments' means are removed) H is held at that
line's value, a quasi-static extrapolation, with coherence 0 to mark it as not measured.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from nposts_sim.errors import InputError


class FRF(NamedTuple):
    f: np.ndarray            # (nf,) Hz, the Welch grid
    H: np.ndarray            # (nf, n_out, n_in) complex, response unit per drive unit
    coherence: np.ndarray    # (nf, n_out) multiple coherence
    n_averages: int
    nperseg: int
    fs: float

    def at(self, f_new: np.ndarray) -> np.ndarray:
        """H on another grid (linear interpolation of the real and imaginary parts; zero
        outside the Welch grid)."""
        re = _interp_lines(f_new, self.f, self.H.real)
        im = _interp_lines(f_new, self.f, self.H.imag)
        return re + 1j * im

    def mean_coherence(self, f_lo: float, f_hi: float) -> np.ndarray:
        """(n_out,) mean multiple coherence over the lines inside [f_lo, f_hi]."""
        sel = (self.f >= f_lo) & (self.f <= f_hi)
        return self.coherence[sel].mean(axis=0)

    def min_coherence(self, f_lo: float, f_hi: float) -> np.ndarray:
        sel = (self.f >= f_lo) & (self.f <= f_hi)
        return self.coherence[sel].min(axis=0)


def _interp_lines(x_new, x, y):
    flat = y.reshape(y.shape[0], -1)
    out = np.empty((len(x_new), flat.shape[1]))
    for k in range(flat.shape[1]):
        out[:, k] = np.interp(x_new, x, flat[:, k], left=0.0, right=0.0)
    return out.reshape((len(x_new),) + y.shape[1:])


def _segments(x, nperseg, hop, win):
    n = x.shape[0]
    starts = range(0, n - nperseg + 1, hop)
    seg = np.stack([x[s:s + nperseg] for s in starts])          # (ns, nperseg, ch)
    seg = seg - seg.mean(axis=1, keepdims=True)
    return np.fft.rfft(seg * win[None, :, None], axis=1)         # (ns, nf, ch)


def identify(u: np.ndarray, y: np.ndarray, fs: float, nperseg: int = 1024,
             min_averages: int | None = None) -> FRF:
    """H1 estimate from drive u (n, n_in) and response y (n, n_out)."""
    u = np.asarray(u, float)
    y = np.asarray(y, float)
    if u.ndim != 2 or y.ndim != 2 or u.shape[0] != y.shape[0]:
        raise InputError(f"identify: u (n, n_in) and y (n, n_out) need the same n, got "
                         f"{u.shape} and {y.shape}")
    n_in = u.shape[1]
    hop = nperseg // 2
    n_avg = (u.shape[0] - nperseg) // hop + 1 if u.shape[0] >= nperseg else 0
    need = min_averages if min_averages is not None else 2 * n_in
    if n_avg < need:
        raise InputError(f"identify: {u.shape[0]} samples give {n_avg} Welch averages of "
                         f"{nperseg}; {n_in} inputs need at least {need} (longer record)")
    win = np.hanning(nperseg + 2)[1:-1]
    X = _segments(u, nperseg, hop, win)
    Y = _segments(y, nperseg, hop, win)
    Suu = np.einsum("sfi,sfj->fij", X, X.conj()) / n_avg
    Syu = np.einsum("sfo,sfi->foi", Y, X.conj()) / n_avg
    Syy = np.einsum("sfo,sfo->fo", Y, Y.conj()).real / n_avg
    f = np.fft.rfftfreq(nperseg, 1.0 / fs)
    H = np.zeros((f.size, y.shape[1], n_in), complex)
    coh = np.zeros((f.size, y.shape[1]))
    scale = np.trace(Suu, axis1=1, axis2=2).real / n_in
    ok = scale > 1e-12 * max(scale.max(), 1e-300)
    # H Suu = Syu  <=>  Suu^T H^T = Syu^T
    Ht = np.linalg.solve(np.transpose(Suu[ok], (0, 2, 1)), np.transpose(Syu[ok], (0, 2, 1)))
    H[ok] = np.transpose(Ht, (0, 2, 1))
    num = np.einsum("foi,fij,foj->fo", H[ok], Suu[ok], H[ok].conj()).real
    den = Syy[ok]
    coh[ok] = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    if ok.any():     # DC (segment means removed) and unexcited low lines: hold the lowest
        first = int(np.argmax(ok))      # identified line's H (quasi-static), coherence 0
        H[:first] = H[first]
    return FRF(f, H, np.clip(coh, 0.0, 1.0), int(n_avg), int(nperseg), float(fs))
