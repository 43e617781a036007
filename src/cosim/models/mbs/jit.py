"""The one place the physics hot paths get compiled: ``njit`` = numba's nopython JIT
with the project's options.

Options: ``cache=True`` (the machine code is kept in ``__pycache__`` beside the source,
so only the first process on a machine pays the compile time, about a second per
kernel), ``nogil=True`` (kernels release the GIL: FMUs stepped from other threads are
not serialised), ``fastmath=False`` (IEEE semantics: the kernels must agree with the
numpy reference implementations in the tests to rounding). ``boundscheck`` stays off.

Kernels take and return numpy arrays and floats only; the callers keep their
state in preallocated arrays and pass them in (no numba objects cross the API).
"""

from __future__ import annotations

import numba

njit = numba.njit(cache=True, nogil=True, fastmath=False)
