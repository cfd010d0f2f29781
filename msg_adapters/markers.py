"""Body poses -> visualization_msgs/MarkerArray (hull, road arms, wheels, dishpans).

Shapes and sizes follow the data sheet (config/ ships the numbers; these are display sizes
only). A body is recognised by its name: hull*, *arm*, *wheel*, *pan* / *post*.
"""
import numpy as np
from visualization_msgs.msg import Marker, MarkerArray

from .stamps import time_msg

__all__ = ["marker_array", "body_kind"]

# kind -> (marker type, scale xyz (m), rgba, local rotation xyzw that aligns the shape)
_Y_AXIS = (0.7071067811865476, 0.0, 0.0, 0.7071067811865476)  # cylinder z -> body y
_SHAPES = {
    "hull": (Marker.CUBE, (6.0, 2.6, 1.2), (0.35, 0.45, 0.3, 0.6), None),
    "arm": (Marker.CUBE, (0.405, 0.08, 0.08), (0.8, 0.6, 0.1, 1.0), None),
    "wheel": (Marker.CYLINDER, (0.70, 0.70, 0.22), (0.1, 0.1, 0.1, 1.0), _Y_AXIS),
    "pan": (Marker.CUBE, (0.90, 0.40, 0.02), (0.6, 0.6, 0.65, 1.0), None),
    "other": (Marker.SPHERE, (0.1, 0.1, 0.1), (1.0, 0.0, 1.0, 1.0), None),
}


def body_kind(name: str) -> str:
    n = name.lower()
    for kind, keys in (("hull", ("hull", "chassis")), ("wheel", ("wheel",)), ("arm", ("arm",)),
                       ("pan", ("pan", "post"))):
        if any(k in n for k in keys):
            return kind
    return "other"


def _qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def marker_array(poses: dict, t: float, frame_id: str = "world", ns: str = "nposts") -> MarkerArray:
    """One marker per body, ids stable in the sorted order of names."""
    out = MarkerArray()
    stamp = time_msg(t)
    for i, name in enumerate(sorted(poses)):
        pos, quat = poses[name]
        pos = np.asarray(pos, dtype=float)
        quat = tuple(float(q) for q in np.asarray(quat, dtype=float))
        mtype, scale, rgba, align = _SHAPES[body_kind(name)]
        if align is not None:
            quat = _qmul(quat, align)
        m = Marker()
        m.header.stamp = stamp
        m.header.frame_id = frame_id
        m.ns = ns
        m.id = i
        m.text = name
        m.type = mtype
        m.action = Marker.ADD
        m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in pos)
        (m.pose.orientation.x, m.pose.orientation.y,
         m.pose.orientation.z, m.pose.orientation.w) = quat
        m.scale.x, m.scale.y, m.scale.z = scale
        m.color.r, m.color.g, m.color.b, m.color.a = rgba
        m.frame_locked = False
        out.markers.append(m)
    return out
