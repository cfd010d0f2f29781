"""The scene's force elements, one row per `type:`: the effect it belongs to (core/effects.py),
its parser (a scene entry -> spec, SceneError naming the key) and its array builder (specs ->
its Model arrays and stable-step entries). One module per element: trusses.py, rotsprings.py,
linsprings.py, beams.py, bricks.py. A new force element adds its kernel (core/, a row of
core/effects.py), its module here and a row in KINDS; parse.py and build.py loop over KINDS.
Rows are in build order: the stable-step estimate sums the elements' contributions per body
in this order (joints first, contact last; build.py)."""
from typing import Callable, NamedTuple

import numpy as np

from . import beams, bricks, linsprings, rotsprings, trusses


class BuildContext(NamedTuple):
    """What an element's array builder may use (scene/build.py)."""
    spec: dict                 # the validated scene
    B: object                  # build._Bodies: names, index, initial x and R, local()
    lam_of: Callable           # (body, r_world, n=None, angular=False) -> mobility (0 if not free)
    limit: object              # core.timestep.Limit: add() the element's stiffness and damping
    inv_I_world: np.ndarray    # (nb, 3, 3) inverse inertia, world frame (0 if not free)
    free: np.ndarray           # (nb,) 1 if the body is free
    eff: set                   # the scene's effects


def _none(elems):
    return []


def _no_state(state, elems):
    return None


class ElementKind(NamedTuple):
    type: str                  # an element's `type:` in the scene
    effect: str                # its effect (core/effects.py): on while the scene has one
    parse: Callable            # (Reader, e, body names) -> e
    arrays: Callable           # (elements, BuildContext) -> {Model field: array}
    implies: Callable = _none  # (elements) -> the other effects they use ("damping", ...)
    init: Callable = _no_state  # (State, elements) -> None: their initial state


def _old(fn):                  # a builder of the signature (elems, spec, B, lam_of, limit)
    return lambda elems, ctx: fn(elems, ctx.spec, ctx.B, ctx.lam_of, ctx.limit)


KINDS = (
    ElementKind(trusses.TYPE, trusses.EFFECT, trusses.parse, trusses.arrays),
    ElementKind(rotsprings.TYPE, rotsprings.EFFECT, rotsprings.parse, rotsprings.arrays,
                rotsprings.implies, rotsprings.init),
    ElementKind(linsprings.TYPE, linsprings.EFFECT, linsprings.parse, linsprings.arrays,
                linsprings.implies, linsprings.init),
    ElementKind("thick_beam", "thick_beams", beams.thick_beam, _old(beams.thick_arrays)),
    ElementKind("thin_beam", "thin_beams", beams.thin_beam, _old(beams.thin_arrays)),
    ElementKind("brick", "bricks", bricks.brick, _old(bricks.brick_arrays)),
)
BY_TYPE = {k.type: k for k in KINDS}
ELEMENT_TYPES = tuple(BY_TYPE)


def of_type(spec, kind, eff=None):
    """The scene's elements of ``kind`` (only while its effect is on, if ``eff`` is given)."""
    if eff is not None and kind.effect not in eff:
        return []
    return [e for e in spec["elements"] if e["type"] == kind.type]
