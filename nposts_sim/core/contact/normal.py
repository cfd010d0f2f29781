"""Penalty normal contact, paper eq 21-23."""
from numba import njit


@njit(cache=True, inline="always")
def normal_force(area, k_p, c_p, s_p, d, d_dot):
    """F_normal = A k_p d + A c_p d_dot (d_dot >= 0) or A s_p c_p d_dot (d_dot < 0), clamped >= 0.

    area A (m^2), k_p (N/m^3), c_p (N s/m^3), s_p (-), d depth (m), d_dot penetration rate (m/s,
    > 0 = deeper). Returns (force N, potential energy 0.5 A k_p d^2 J, damping power W >= 0) where
    damping power = (F - A k_p d) d_dot (the clamp only ever removes damping force).
    """
    fk = area * k_p * d
    if d_dot >= 0.0:
        f = fk + area * c_p * d_dot
    else:
        f = fk + area * s_p * c_p * d_dot
    if f < 0.0:
        f = 0.0
    return f, 0.5 * fk * d, (f - fk) * d_dot
