"""Helpers: short excerpts of a shipped lab-twin bag and tiny synthetic bags."""
from pathlib import Path

import numpy as np

from nposts_sim.io.bags import ARM_NAMES, POST_NAMES, TOPICS, RigBagWriter, read_rig_bag

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "bags" / "shake_70mm_1.0hz"


def write_excerpt(src, dst, t_end=3.0):
    """First t_end seconds of a bag's post commands, post states and measured arm angles."""
    rec = read_rig_bag(src)
    with RigBagWriter(dst, "mcap") as w:
        for i in np.flatnonzero(rec.post_cmd.t <= t_end + 1e-9):
            ti = float(rec.post_cmd.t[i])
            w.write_float_array(TOPICS["post_cmd"], ti, rec.post_cmd.position[i])
            w.write_joint_state(TOPICS["posts"], ti, POST_NAMES, rec.posts.position[i],
                                rec.posts.velocity[i], rec.posts.effort[i])
            w.write_joint_state(TOPICS["lab_arms"], ti, ARM_NAMES, rec.lab_arms.position[i])
    return Path(dst)
