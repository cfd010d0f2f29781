"""Scene files: YAML -> validated spec -> core arrays."""
from pathlib import Path

from nposts_sim.errors import InputError

from .errors import SceneError
from .parse import parse_scene


def load_scene(path_or_dict, extra_sections=("contact", "rig", "outputs")):
    """Load and validate a scene from a YAML path, a scene name in config/scenes, or a dict."""
    if isinstance(path_or_dict, dict):
        return parse_scene(path_or_dict, source="<dict>", extra_sections=extra_sections)
    from nposts_sim.paths import config_dir, load_yaml
    p = Path(path_or_dict)
    if not p.exists() and not p.suffix:
        cand = config_dir() / "scenes" / f"{p.name}.yaml"
        if cand.exists():
            p = cand
    if not p.exists():
        raise InputError(f"scene {str(path_or_dict)!r}: no such file (nor a scene of that "
                         f"name in {config_dir() / 'scenes'})")
    return parse_scene(load_yaml(p), source=str(p), extra_sections=extra_sections)


__all__ = ["load_scene", "parse_scene", "SceneError"]
