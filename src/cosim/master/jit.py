"""Compiling the master's per-step kernels (power bonds, non-finite guard) with numba.

IEEE arithmetic (no ``fastmath``: no reassociation, no fused multiply-adds), so that a
kernel gives the bits of the same operations in Python; cached on disk where numba
finds a writable cache folder (beside the source, else the user cache), else compiled
once per process. numba is imported when the first kernel is compiled.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

log = logging.getLogger(__name__)


def compiled(func: Callable[..., Any]) -> Callable[..., Any]:
    """``func`` compiled with the project's options (``cosim.models.mbs.jit.njit``:
    nopython, releasing the GIL, IEEE arithmetic, cached), uncached when no cache
    folder is writable."""
    import numba

    from cosim.models.mbs.jit import njit

    try:
        return njit(func)
    except RuntimeError as exc:  # no writable cache folder
        log.debug("%s: not cached (%s)", func.__name__, exc)
        return numba.njit(cache=False, nogil=True, fastmath=False)(func)
