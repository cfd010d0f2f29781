"""A small launcher (there is no `ros2 launch` here): the ROS validation workflow as three
processes over DDS in an isolated domain: rig_node (lockstep) <- bag_replay, comparator_node."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _env():
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(os.getpid() % 101 + 1))
    env["ROS_LOCALHOST_ONLY"] = "1"
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


class NodeProcess:
    """`python -m MODULE --ros-args -p k:=v ...` in `env`, its output in `log_path`; used by
    the launcher, the DDS tests and the node benchmark."""

    def __init__(self, module, params, log_path, env):
        args = [sys.executable, "-m", module, "--ros-args"]
        for k, v in params.items():
            args += ["-p", f"{k}:={v}"]
        self.log_path = Path(log_path)
        self._log = open(self.log_path, "w")
        self.proc = subprocess.Popen(args, cwd=REPO, env=env, stdout=self._log,
                                     stderr=subprocess.STDOUT)

    def wait(self, timeout):
        """Exit status within timeout s (subprocess.TimeoutExpired otherwise)."""
        return self.proc.wait(timeout)

    def log(self) -> str:
        self._log.flush()
        return self.log_path.read_text()

    def tail(self, n=15) -> str:
        return "\n".join(self.log().splitlines()[-n:])

    def stop(self, sig=signal.SIGINT, timeout=20.0) -> int:
        """Signal a running process (SIGINT: clean shutdown), kill it after timeout s;
        returns its exit status."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()
        return self.proc.returncode


def ros_replay(bag, out_dir, scene="rig_default", run=None, timeout_s=900.0):
    """Replay `bag` through rig_node (lockstep) with comparator_node; returns the report."""
    from nposts_sim.errors import NpostsError
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    bag = Path(bag)
    if not bag.exists():
        raise NpostsError(f"bag {bag} not found")
    env = _env()
    name = run or bag.name
    from nposts_sim.rig.excitations import run_by_name
    try:
        spec = run_by_name(name)
    except NpostsError:
        spec = None
    comp_params = {"out_dir": str(out / "report"), "timeout_s": 5.0, "bag": str(bag)}
    if spec is not None:
        comp_params.update(kind="harmonic" if spec.is_harmonic else "ramp",
                           frequency_hz=float(spec.freq_hz or 0.0), duration_s=float(spec.duration_s))
    procs = []
    t0 = time.monotonic()
    try:
        rig = NodeProcess("nposts_sim.nodes.rig_node", {"mode": "lockstep", "scene": scene},
                          out / "rig_node.log", env)
        comp = NodeProcess("nposts_sim.nodes.comparator_node", comp_params, out / "comparator.log", env)
        procs = [rig, comp]
        rep = NodeProcess("nposts_sim.nodes.bag_replay", {"bag": str(bag)}, out / "bag_replay.log", env)
        procs.append(rep)
        if rep.wait(timeout_s) != 0:
            raise NpostsError(f"bag_replay failed: see {out / 'bag_replay.log'}")
        if comp.wait(120) != 0:
            raise NpostsError(f"comparator_node failed: see {out / 'comparator.log'}")
    except subprocess.TimeoutExpired:
        raise NpostsError(f"the ROS replay did not finish within {timeout_s:.0f} s; logs in {out}")
    finally:
        for p in procs:
            p.stop()
    wall = time.monotonic() - t0
    report = json.loads((out / "report" / "report.json").read_text())
    return report, wall
