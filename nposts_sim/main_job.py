"""The README's main job: replay the shipped shake_70mm_1.0hz lab bag through the ROS path
(bag_replay -> rig_node in lockstep -> comparator_node, three processes over DDS) and print
the comparator's report: how far the model is from the (synthetic) measurement."""
from pathlib import Path

from nposts_sim.launch import REPO, ros_replay

BAG = REPO / "bags" / "shake_70mm_1.0hz"
METRICS = ("rms_error_deg", "peak_error_deg", "magnitude_difference_pct", "phase_lag_deg",
           "correlation")


def main_job(out="out/main"):
    out = Path(out)
    print(f"replaying {BAG.relative_to(REPO)} through rig_node (lockstep) over DDS ...", flush=True)
    report, wall = ros_replay(BAG, out)
    print(f"done in {wall:.1f} s wall; report in {out / 'report'} (report.md, report.json, plots, bag)\n")
    print(f"{'arm':>8} " + " ".join(f"{m:>24}" for m in METRICS))
    for lab, row in list(report["arms"].items()) + [("overall", report["overall"])]:
        print(f"{lab:>8} " + " ".join(f"{row[m]:24.3f}" for m in METRICS))
    asym = report.get("left_right_asymmetry_pct", {})
    print(f"\nleft/right asymmetry: measured {asym.get('measured', float('nan')):.1f} %, "
          f"model {asym.get('model', float('nan')):.1f} %")
    return 0
