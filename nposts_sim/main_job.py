"""The README's main job (until the ROS replay workflow lands): one Table 1 run on the
default rig scene, with its bag, CSV, plot and summary."""
from pathlib import Path

from nposts_sim.rig.runner import run_excitation


def main_job(out="out/main"):
    from nposts_sim.cli import _print_run, _progress
    out = Path(out) / "shake_70mm_1.0hz"
    s = run_excitation(None, "shake_70mm_1.0hz", out, progress=_progress())
    _print_run(s, out)
    return 0
