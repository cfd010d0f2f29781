"""The table of force elements (scene/elements.py): each row's effect is a row of the core's
table of effects, the parser accepts exactly the table's types, and a scene's effects and
flags follow its elements through the table."""
import pytest

from nposts_sim.core.effects import EFFECT_NAMES, flag
from nposts_sim.scene import load_scene
from nposts_sim.scene.elements import ELEMENT_TYPES, KINDS
from nposts_sim.scene.errors import SceneError


def test_every_element_kind_has_an_effect_row():
    assert len({k.type for k in KINDS}) == len(KINDS)
    for k in KINDS:
        assert k.effect in EFFECT_NAMES, k


def _scene(elements):
    return {"bodies": [{"name": "a", "fixed": True}, {"name": "b", "mass": 1.0, "inertia": [0.1, 0.1, 0.1],
                                                  "position": [0, 0, -1]}],
            "elements": elements}


def test_a_scene_names_the_effects_of_its_elements_only():
    truss = {"name": "t", "type": "truss", "body1": "a", "point1": [0, 0, 0], "body2": "b",
             "point2": [0, 0, -1], "stiffness": 100.0}
    spring = {"name": "s", "type": "linear_spring", "body1": "a", "point1": [0, 0, 0], "body2": "b",
              "point2": [0, 0, -1], "axis": [0, 0, 1], "stiffness": 10.0, "damping": 1.0}
    assert load_scene(_scene([truss]))["effects"] == ["gravity", "trusses"]
    # a damped linear spring implies "damping" (its module's implies())
    assert load_scene(_scene([spring]))["effects"] == ["gravity", "damping", "linear_springs"]
    from nposts_sim.scene.build import build
    b = build(load_scene(_scene([truss])), dt=1e-3)
    on = {n for n in EFFECT_NAMES if b.model.eff[flag(n)]}
    assert on == {"gravity", "trusses"} and b.truss_names == ["t"] and b.rs_names == []


def test_an_unknown_element_type_lists_the_tables_types():
    with pytest.raises(SceneError, match="elements\\[0\\].type: must be one of " + ", ".join(ELEMENT_TYPES)):
        load_scene(_scene([{"name": "x", "type": "spring"}]))
