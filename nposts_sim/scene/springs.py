"""What the tabulated springs (rotational, linear) share: their tables, damping and stops in
the scene, and their padded kernel arrays. Each spring type's own module: rotsprings.py,
linsprings.py."""
import numpy as np


def table(r, key, xname, yname, *, nonneg_x=False, monotone_y=False):
    """`key: {xname: [...], yname: [...], scale}` -> (x, y * scale); x strictly increasing."""
    t = r.mapping(key)
    x = t.array(xname, min_len=2)
    y = t.array(yname, min_len=2)
    scale = t.number("scale", 1.0, positive=True)
    t.done()
    if x.shape != y.shape:
        t.fail(yname, f"has {len(y)} values but {xname} has {len(x)}")
    if np.any(np.diff(x) <= 0):
        i = int(np.argmax(np.diff(x) <= 0))
        t.fail(xname, f"must be strictly increasing (entry {i + 1} = {x[i + 1]:g} after {x[i]:g})")
    if nonneg_x and x[0] != 0.0:
        t.fail(xname, "must start at 0 (the table is mirrored as an odd function)")
    if monotone_y and (y[0] != 0.0 or np.any(np.diff(y) < 0)):
        t.fail(yname, "must start at 0 and be non-decreasing (a damping curve dissipates)")
    return x, y * scale


def load_curve(r, key, xname, yname, free_key):
    """A spring's load: the table `key` {xname, yname}, or a linear `stiffness` about
    `free_key` (a two-point table through the free position with slope -stiffness); both
    given is an error naming `stiffness`."""
    if r.has(key) and r.has("stiffness"):
        r.fail("stiffness", f"give either a {key} table or a linear stiffness, not both")
    if r.has(key):
        return table(r, key, xname, yname)
    k = r.number("stiffness", 0.0, nonneg=True)
    free = r.number(free_key, 0.0)
    return np.array([free - 1.0, free + 1.0]), np.array([k, -k])


def stops(r):
    """Optional `stops: {lower, upper, stiffness, damping}` (rotational: rad, linear: m)."""
    s = r.mapping("stops", None)
    if s is None:
        return None
    out = {"lower": s.number("lower", -np.inf), "upper": s.number("upper", np.inf),
           "stiffness": s.number("stiffness", positive=True),
           "damping": s.number("damping", 0.0, nonneg=True)}
    s.done()
    if out["lower"] >= out["upper"]:
        s.fail("upper", "upper stop must be above the lower stop")
    return out


def damping(r, xname, yname):
    """`damping:` a table {xname, yname} (odd, from 0) or one coefficient (default 0)."""
    if isinstance(r.data.get("damping"), dict):
        return table(r, "damping", xname, yname, nonneg_x=True, monotone_y=True)
    c = r.number("damping", 0.0, nonneg=True)
    return np.array([0.0, 1.0]), np.array([0.0, c])


def damped(elements) -> bool:
    """Some element's damping table is not zero (the effect "damping")."""
    return any(np.any(e["damping"][1] != 0) for e in elements)


def spring_arrays(prefix, elements, load_key, vectors, scalars):
    """Zeroed kernel arrays of tabulated springs (rotational, linear): body indices, table
    lengths, 3-vectors, the load and damping tables (padded to the longest), scalars."""
    n = len(elements)
    ntk = max([len(e[load_key][0]) for e in elements] + [2])
    ntd = max([len(e["damping"][0]) for e in elements] + [2])
    shapes = {**dict.fromkeys(("b1", "b2", "kn", "dn"), None), **dict.fromkeys(vectors, (n, 3)),
              **dict.fromkeys(("kx", "ky", "kc"), (n, ntk)), **dict.fromkeys(("dx", "dy"), (n, ntd)),
              **dict.fromkeys(scalars, (n,))}
    return {prefix + k: np.zeros(n, dtype=np.int64) if shape is None else np.zeros(shape)
            for k, shape in shapes.items()}


def padded_table(out, prefix, i, x, y):
    """Row i of a padded table: its length (prefix n), abscissae (x) and values (y)."""
    out[prefix + "n"][i] = len(x)
    out[prefix + "x"][i, :len(x)] = x
    out[prefix + "y"][i, :len(x)] = y
