"""The one place the physics hot paths get compiled: ``njit`` = numba's nopython JIT
with the project's options.

Options: ``cache=True`` (the machine code is kept in ``__pycache__`` beside the source,
so only the first process on a machine pays the compile time, about a second per
kernel), ``nogil=True`` (kernels release the GIL: FMUs stepped from other threads are
not serialised), ``fastmath=False`` (IEEE semantics: the kernels must agree with the
numpy reference implementations in the tests to rounding). ``boundscheck`` stays off.

numba checks a cached kernel only against its own source file, not against the
compiled functions it calls from other files: editing a law in one module would leave
a stale kernel of another. So at import this module compares a digest of every source
file of ``cosim.models`` with the one the caches were built from and drops all cached
kernels of the package when it differs.

Kernels take and return numpy arrays and floats only; the callers keep their
state in preallocated arrays and pass them in (no numba objects cross the API).
"""

from __future__ import annotations

import hashlib
import logging
from pathlib import Path

import numba

logger = logging.getLogger(__name__)

MODELS = Path(__file__).resolve().parents[1]  #: the cosim.models package
STAMP = MODELS / "__pycache__" / "numba_sources.sha256"


def sources_digest(root: Path = MODELS) -> str:
    """SHA-256 over the paths and contents of the package's .py files."""
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def drop_stale_caches(root: Path = MODELS, stamp: Path = STAMP) -> bool:
    """Delete the package's numba cache files (*.nbi, *.nbc) if the sources changed
    since they were built; returns True when it did. A read-only install keeps its
    caches as they are (numba then compiles in memory)."""
    digest = sources_digest(root)
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    try:
        for f in root.rglob("__pycache__/*.nb[ic]"):
            f.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError as exc:
        logger.debug("numba caches of %s not refreshed: %s", root, exc)
        return False
    logger.debug("sources of %s changed: numba caches dropped", root)
    return True


drop_stale_caches()

njit = numba.njit(cache=True, nogil=True, fastmath=False)
