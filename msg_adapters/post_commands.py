"""std_msgs/Float64MultiArray <-> post displacement vector (ros2_control forward command).

The forward_command_controller convention: `data` holds one value per joint in the
controller's joint order (here the data sheet's post order L1..L6 R1..R6), layout empty.
"""
import numpy as np
from std_msgs.msg import Float64MultiArray

from .errors import AdapterError

__all__ = ["post_z_from_msg", "msg_from_post_z"]


def post_z_from_msg(msg: Float64MultiArray, n_posts: int = 12) -> np.ndarray:
    """(n_posts,) displacements in m; raises AdapterError(wrong_length | non_finite)."""
    z = np.asarray(msg.data, dtype=float)
    if z.shape != (n_posts,):
        raise AdapterError("wrong_length", f"expected {n_posts} values, got {z.size}")
    if not np.all(np.isfinite(z)):
        raise AdapterError("non_finite", f"NaN/Inf in command at index {int(np.flatnonzero(~np.isfinite(z))[0])}")
    return z


def msg_from_post_z(z) -> Float64MultiArray:
    return Float64MultiArray(data=[float(v) for v in np.asarray(z, dtype=float).ravel()])
