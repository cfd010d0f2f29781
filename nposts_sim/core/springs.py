"""Truss / spring-damper element [9]: F = k (l - l0) + c l_dot along the element.

With tension_only the element is a slack strap: no force while l <= l0 and never pushes.
Energy 0.5 k (l - l0)^2 while active, dissipated power c l_dot^2 while active.
"""
import numpy as np
from numba import njit

from .config import JIT_INLINE
from .rotation import apply_force, point_state


@njit(**JIT_INLINE)
def truss_forces(b1s, b2s, r1, r2, ks, cs, l0s, tension, x, R, v, w, F, T):
    epot = 0.0
    pdiss = 0.0
    for e in range(b1s.shape[0]):
        b1 = b1s[e]
        b2 = b2s[e]
        r1x, r1y, r1z = r1[e, 0], r1[e, 1], r1[e, 2]
        r2x, r2y, r2z = r2[e, 0], r2[e, 1], r2[e, 2]
        p1x, p1y, p1z, v1x, v1y, v1z = point_state(x, R, v, w, b1, r1x, r1y, r1z)
        p2x, p2y, p2z, v2x, v2y, v2z = point_state(x, R, v, w, b2, r2x, r2y, r2z)
        dx, dy, dz = p2x - p1x, p2y - p1y, p2z - p1z
        ln = np.sqrt(dx * dx + dy * dy + dz * dz)
        if ln < 1e-15:
            continue
        ux, uy, uz = dx / ln, dy / ln, dz / ln
        ldot = (v2x - v1x) * ux + (v2y - v1y) * uy + (v2z - v1z) * uz
        stretch = ln - l0s[e]
        fs = ks[e] * stretch
        fd = cs[e] * ldot
        if tension[e] == 1:
            if stretch <= 0.0:
                continue
            if fs + fd < 0.0:
                fd = -fs
        f = fs + fd
        apply_force(R, F, T, b1, r1x, r1y, r1z, f * ux, f * uy, f * uz)
        apply_force(R, F, T, b2, r2x, r2y, r2z, -f * ux, -f * uy, -f * uz)
        epot += 0.5 * ks[e] * stretch * stretch
        pdiss += fd * ldot
    return epot, pdiss
