"""Scene validation: each malformed scene gives one SceneError naming the key path; random
malformations only ever raise InputError subclasses; every example loads."""
import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nposts_sim.errors import InputError
from nposts_sim.scene import SceneError, load_scene
from nposts_sim.scene.build import build

EXAMPLES = Path(__file__).resolve().parents[2] / "config/scenes/examples"
BASE = yaml.safe_load((EXAMPLES / "spring_mass.yaml").read_text())


@pytest.mark.parametrize("name", ["pendulum", "spring_mass", "tumbling_body", "chain"])
def test_every_example_scene_loads_and_builds(name):
    spec = load_scene(EXAMPLES / f"{name}.yaml")
    assert spec["name"] == name
    assert build(spec).dt > 0


def mutate(fn):
    d = copy.deepcopy(BASE)
    fn(d)
    return d


CASES = {
    "unknown key": (lambda d: d["bodies"][1].update(colour="red"), "bodies[1].colour"),
    "unknown top-level key": (lambda d: d.update(gravty=[0, 0, 0]), "gravty"),
    "missing reference": (lambda d: d["joints"][0].update(body2="nobody"), "joints[0].body2"),
    "missing key": (lambda d: d["bodies"][1].pop("mass"), "bodies[1].mass"),
    "non-positive mass": (lambda d: d["bodies"][1].update(mass=0.0), "bodies[1].mass"),
    "negative mass": (lambda d: d["bodies"][1].update(mass=-2.0), "bodies[1].mass"),
    "inertia not symmetric": (lambda d: d["bodies"][1].update(
        inertia=[[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]), "bodies[1].inertia"),
    "inertia not positive definite": (lambda d: d["bodies"][1].update(
        inertia=[1.0, -1.0, 1.0]), "bodies[1].inertia"),
    "damping table not monotonic": (lambda d: d.setdefault("elements", []).append(
        {"name": "rs", "type": "rotational_spring", "body1": "ground", "body2": "slider",
         "axis": [0, 0, 1], "damping": {"rate": [0, 1, 2], "moment": [0, 5, 3]}}),
        "elements[1].damping.moment"),
    "wrong vector shape": (lambda d: d["bodies"][1].update(position=[0.2, 0.0]),
                           "bodies[1].position"),
    "duplicate body names": (lambda d: d["bodies"].append(dict(d["bodies"][1])), "bodies"),
    "duplicate element names": (lambda d: d["joints"][0].update(name="spring"),
                                "joints/elements"),
    "unknown joint type": (lambda d: d["joints"][0].update(type="hinge"), "joints[0].type"),
    "unknown effect": (lambda d: d.update(effects=["gravity", "magnetism"]), "effects"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_malformed_scene_gives_one_scene_error_naming_the_key_path(case):
    fn, path = CASES[case]
    with pytest.raises(SceneError) as err:
        load_scene(mutate(fn))
    assert err.value.key_path == path
    assert str(err.value).startswith(path + ":") or f" {path}:" in str(err.value)


def test_scene_error_from_a_file_names_the_file(tmp_path):
    d = mutate(lambda d: d["bodies"][1].update(mass=0.0))
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(SceneError, match=r"bad\.yaml: bodies\[1\]\.mass"):
        load_scene(p)


# --- property test: random malformations -----------------------------------------------

JUNK = st.one_of(st.none(), st.booleans(), st.integers(-10, 10), st.floats(allow_nan=True),
                 st.text(max_size=5), st.lists(st.floats(-1e3, 1e3), max_size=4),
                 st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
                 st.just([[1, 2, 3], [4, 5]]), st.just("nobody"), st.just(-1e30),
                 st.just(1e-300))
# (a coordinate of 1e300 is kept out: see test_absurd_coordinates_give_a_scene_error)


def _paths(node, prefix=()):
    """Every (container, key) location in the scene tree."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append((prefix, k))
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append((prefix, i))
            out += _paths(v, prefix + (i,))
    return out


def _at(d, prefix):
    for k in prefix:
        d = d[k]
    return d


BASES = [yaml.safe_load((EXAMPLES / f"{n}.yaml").read_text()) for n in
         ("pendulum", "spring_mass", "tumbling_body", "chain")]


@st.composite
def malformed(draw):
    d = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 3))):
        # 'inertia' is left alone: a non-numeric inertia is a known bug, see
        # test_non_numeric_inertia_gives_a_scene_error (kept out so the search finds others)
        locs = [(p, k) for p, k in _paths(d) if k != "inertia" and "inertia" not in p]
        prefix, key = draw(st.sampled_from(locs))
        parent = _at(d, prefix)
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "replace":
            parent[key] = copy.deepcopy(draw(JUNK))
        elif action == "delete":
            del parent[key]
        elif isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=6))] = copy.deepcopy(draw(JUNK))
        else:
            parent.append(copy.deepcopy(draw(JUNK)))
    return d


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(malformed())
def test_malformed_scenes_only_raise_input_errors(d):
    try:
        spec = load_scene(d)
        build(spec)                         # the builder's own checks (dt, reference vectors)
    except InputError:
        pass
    # anything else (KeyError, TypeError, ZeroDivisionError, LinAlgError ...) fails the test


@pytest.mark.parametrize("bad", ["", "abc", [[1, 2], [3]]])
def test_non_numeric_inertia_gives_a_scene_error(bad):
    with pytest.raises(SceneError) as err:
        load_scene(mutate(lambda d: d["bodies"][1].update(inertia=bad)))
    assert err.value.key_path == "bodies[1].inertia"


def test_absurd_coordinates_give_a_scene_error():
    d = yaml.safe_load((EXAMPLES / "chain.yaml").read_text())
    d["bodies"][1]["position"] = [-1e300, 0.0, 0.0]
    with pytest.raises(InputError):
        build(load_scene(d))


def test_a_vanishing_stable_step_gives_a_scene_error():
    # found by the property test above: a 1e-300 kg bob makes the automatic dt 0 (it used to
    # end in an OverflowError computing the steps per output sample)
    d = yaml.safe_load((EXAMPLES / "pendulum.yaml").read_text())
    d["bodies"][1]["mass"] = 1e-300
    d["solver"] = {"output_rate": 1000.0}
    with pytest.raises(SceneError, match="stable time step estimate is 0 s"):
        build(load_scene(d))
