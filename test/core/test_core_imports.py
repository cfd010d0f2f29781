"""The solver core imports numpy and numba only: never rclpy, rosbags or yaml.

numba itself tries `import yaml` (numba/core/config.py, optional .numba_config.yaml), so a
plain sys.modules check would blame the core for numba's import. The subprocess instead
installs an import hook that records every attempt to import a forbidden package together
with the importing file, and refuses it (numba's import is optional and survives that).
"""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = r"""
import importlib, importlib.abc, json, pkgutil, sys, traceback
FORBIDDEN = ("rclpy", "rosbags", "yaml")
attempts = []

class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in FORBIDDEN:
            files = [f.filename for f in traceback.extract_stack()
                     if "importlib" not in f.filename and f.filename != "<string>"]
            attempts.append([name, files[-1] if files else "?"])
            raise ImportError(f"blocked {name}")
        return None

sys.meta_path.insert(0, Block())
import nposts_sim.core as core
names = ["nposts_sim.core"] + [m.name for m in pkgutil.walk_packages(core.__path__, "nposts_sim.core.")]
for n in names:
    importlib.import_module(n)
loaded = sorted(m for m in sys.modules if m.split(".")[0] in FORBIDDEN and sys.modules[m])
print(json.dumps({"modules": names, "attempts": attempts, "loaded": loaded}))
"""


def test_solver_core_never_imports_rclpy_rosbags_or_yaml():
    out = subprocess.run([sys.executable, "-c", SCRIPT], cwd=ROOT, capture_output=True,
                         text=True, timeout=300,
                         env={"NUMBA_CACHE_DIR": str(ROOT / ".cache/numba"), "PATH": "/usr/bin:/bin"})
    assert out.returncode == 0, out.stderr      # every core module imports without them
    rep = json.loads(out.stdout.strip().splitlines()[-1])
    assert len(rep["modules"]) >= 15            # every module under core/ and core/contact/
    assert rep["loaded"] == []
    from_project = [a for a in rep["attempts"] if "nposts_sim" in a[1]]
    assert from_project == [], from_project
    # the only attempt allowed is numba's optional config reader
    assert all("numba" in a[1] for a in rep["attempts"]), rep["attempts"]
