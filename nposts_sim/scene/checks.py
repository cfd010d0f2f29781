"""Small typed readers for validated scene values (raise SceneError with the key path)."""
import math
import re

import numpy as np

from nposts_sim.limits import MAX_ABS_NUMBER

from .errors import SceneError

MAX_COORD = 1e6     # m: a scene larger than 1000 km is an input error, not a model
MAX_SPEED = 1e4     # m/s
MAX_SPIN = 1e5      # rad/s

_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


class Reader:
    """Reads one mapping of the scene, remembering which keys were used."""

    def __init__(self, data, path, source=None):
        if not isinstance(data, dict):
            raise SceneError(path, f"expected a mapping, got {type(data).__name__}", source)
        self.data, self.path, self.source = data, path, source
        self.used = set()

    def sub(self, key):
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key, problem):
        raise SceneError(self.sub(key) if key else self.path, problem, self.source)

    def has(self, key):
        return key in self.data

    def raw(self, key, default=..., required=False):
        self.used.add(key)
        if key not in self.data:
            if required or default is ...:
                self.fail(key, "missing required key")
            return default
        return self.data[key]

    def number(self, key, default=..., positive=False, nonneg=False, lo=None, hi=None):
        v = self.raw(key, default)
        if v is default and default is not ...:
            return default
        if isinstance(v, str) and _FLOAT.fullmatch(v.strip()):
            v = float(v)  # YAML 1.1 reads 1e6 / 2.0e6 (no sign in the exponent) as a string
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(key, f"expected a number, got {v!r}")
        v = float(v)
        if not math.isfinite(v):
            self.fail(key, f"must be finite, got {v}")
        if abs(v) > MAX_ABS_NUMBER:
            self.fail(key, f"{v:g} is outside the accepted range |x| <= {MAX_ABS_NUMBER:g} "
                           "(docs/limits.md)")
        if positive and v <= 0:
            self.fail(key, f"must be positive, got {v:g}")
        if nonneg and v < 0:
            self.fail(key, f"must not be negative, got {v:g}")
        if lo is not None and v < lo:
            self.fail(key, f"must be >= {lo:g}, got {v:g}")
        if hi is not None and v > hi:
            self.fail(key, f"must be <= {hi:g}, got {v:g}")
        return v

    def integer(self, key, default=..., lo=None, hi=None):
        v = self.raw(key, default)
        if v is default and default is not ...:
            return default
        if isinstance(v, bool) or not isinstance(v, int):
            self.fail(key, f"expected an integer, got {v!r}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            self.fail(key, f"must be in [{lo}, {hi}], got {v}")
        return v

    def boolean(self, key, default=...):
        v = self.raw(key, default)
        if not isinstance(v, bool):
            self.fail(key, f"expected true or false, got {v!r}")
        return v

    def string(self, key, default=..., choices=None):
        v = self.raw(key, default)
        if v is default and default is not ... and default is None:
            return v
        if not isinstance(v, str) or not v:
            self.fail(key, f"expected a non-empty string, got {v!r}")
        if choices is not None and v not in choices:
            self.fail(key, f"must be one of {', '.join(choices)}; got {v!r}")
        return v

    def array(self, key, shape=None, default=..., unit=False, min_len=None, limit=None):
        v = self.raw(key, default)
        if v is default and default is not ...:
            return None if default is None else np.array(default, dtype=float)
        try:
            a = np.array(v, dtype=float)
        except (TypeError, ValueError):
            self.fail(key, f"expected numbers, got {v!r}")
        if a.dtype == object or (shape is not None and a.shape != shape):
            want = "x".join(str(s) for s in shape) if shape else "array"
            self.fail(key, f"wrong shape: expected {want}, got {list(a.shape) or 'a scalar'}")
        if a.ndim == 0:
            self.fail(key, "expected a list of numbers")
        if min_len is not None and (a.ndim != 1 or len(a) < min_len):
            self.fail(key, f"expected a list of at least {min_len} numbers")
        if not np.all(np.isfinite(a)):
            self.fail(key, "contains a non-finite value")
        if a.size and np.max(np.abs(a)) > MAX_ABS_NUMBER:
            self.fail(key, f"{np.max(np.abs(a)):g} is outside the accepted range |x| <= "
                           f"{MAX_ABS_NUMBER:g} (docs/limits.md)")
        if limit is not None and np.max(np.abs(a)) > limit:
            self.fail(key, f"values beyond +-{limit:g} are not physical here (got {np.max(np.abs(a)):g})")
        if unit:
            n = np.linalg.norm(a)
            if n < 1e-12:
                self.fail(key, "must be a nonzero vector")
            a = a / n
        return a

    def mapping(self, key, default=...):
        v = self.raw(key, default)
        if v is default and default is not ...:
            return None if default is None else Reader(default, self.sub(key), self.source)
        return Reader(v, self.sub(key), self.source)

    def items(self, key, default=()):
        v = self.raw(key, list(default))
        if not isinstance(v, list):
            self.fail(key, f"expected a list, got {type(v).__name__}")
        return [Reader(item, f"{self.sub(key)}[{i}]", self.source) for i, item in enumerate(v)]

    def done(self):
        extra = sorted(set(self.data) - self.used, key=str)
        if extra:
            self.fail(extra[0], "unknown key" + (
                f" (known here: {', '.join(sorted(self.used))})" if self.used else ""))


def body_ref(r, key, names):
    """The body name at `key`, one of `names` (a SceneError naming the key otherwise)."""
    n = r.string(key)
    if n not in names:
        r.fail(key, f"unknown body {n!r} (bodies: {', '.join(names)})")
    return n


def node_list(r, bodies, count, word):
    """`nodes`: `count` distinct body names (word: "three", "eight", ... for the message)."""
    nodes = r.raw("nodes")
    if not (isinstance(nodes, list) and len(nodes) == count and all(n in bodies for n in nodes)):
        r.fail("nodes", f"expected {word} body names, got {nodes!r}")
    if len(set(nodes)) != count:
        r.fail("nodes", f"the {word} nodes must differ")
    return list(nodes)
