"""Pure functions between ROS 2 messages and numpy arrays (no node objects, no I/O).

One module per message family; every decoder validates its input and raises AdapterError
with a `reason` the rig node counts (non_finite, wrong_length, unknown_joint, ...).
"""
from .errors import AdapterError

__all__ = ["AdapterError"]
