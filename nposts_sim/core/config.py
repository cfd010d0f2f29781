"""Solver-wide compile flags, kept in one place.

Performance rules for the kernels (numba 0.68, measured on this code):
- Only `run_steps` receives the Model/State NamedTuples; it binds their arrays to locals once
  and passes plain arrays down. Passing a tuple of ~50 arrays into a call that LLVM does not
  inline costs an NRT incref + decref per member per call (~0.5 us).
- No array views in loops (`a[i]`, `a[:]`): index elements (`a[i, 0]`); a view costs ~0.1 us.
- No tuples of arrays (`a, b = s.x, s.v`): each tuple build costs as much as a view.
"""
JIT = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")
# per-pass kernels are inlined into the time loop at the Numba IR level
JIT_INLINE = dict(JIT, inline="always")
