"""Vectorised rotation helpers on stacks of quaternions, matrices and 3-vectors.

Every function takes arrays with a leading batch axis (``(n, 4)``, ``(n, 3, 3)``,
``(n, 3)``) and does its work in a handful of numpy calls, whatever n (set-up code and
the tests' reference evaluations; the hot paths are compiled kernels). A rotation
matrix ``R`` maps frame vectors into the parent (world) frame. Quaternions are
(w, x, y, z) unless the name says ``xyzw`` (Pinocchio's storage order in configuration
vectors).
"""

from __future__ import annotations

import numpy as np


def quat_wxyz_to_matrix(q: np.ndarray) -> np.ndarray:
    """(n, 4) unit quaternions (w, x, y, z) -> (n, 3, 3) rotation matrices."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    R = np.empty((q.shape[0], 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def quat_xyzw_to_matrix(q: np.ndarray) -> np.ndarray:
    """(n, 4) unit quaternions (x, y, z, w) -> (n, 3, 3) rotation matrices."""
    return quat_wxyz_to_matrix(q[:, [3, 0, 1, 2]])


def rotvec_to_matrix(th: np.ndarray) -> np.ndarray:
    """(n, 3) rotation vectors (rad) -> (n, 3, 3) rotation matrices (Rodrigues)."""
    a2 = np.einsum("ni,ni->n", th, th)
    a = np.sqrt(a2)
    small = a < 1e-6
    s = np.where(small, 1.0 - a2 / 6.0, np.sin(a) / np.where(small, 1.0, a))
    c = np.where(small, 0.5 - a2 / 24.0, (1.0 - np.cos(a)) / np.where(small, 1.0, a2))
    x, y, z = th[:, 0], th[:, 1], th[:, 2]
    R = np.empty((th.shape[0], 3, 3))
    R[:, 0, 0] = 1.0 - c * (y * y + z * z)
    R[:, 1, 1] = 1.0 - c * (x * x + z * z)
    R[:, 2, 2] = 1.0 - c * (x * x + y * y)
    R[:, 0, 1] = c * x * y - s * z
    R[:, 1, 0] = c * x * y + s * z
    R[:, 0, 2] = c * x * z + s * y
    R[:, 2, 0] = c * x * z - s * y
    R[:, 1, 2] = c * y * z - s * x
    R[:, 2, 1] = c * y * z + s * x
    return R


def buffer_view(first: np.ndarray, second: np.ndarray, n: int, width: int) -> np.ndarray:
    """Writable (n, width) float64 view over n equally spaced records of a C++ vector
    (e.g. Pinocchio's ``data.oMi``), from numpy views ``first`` and ``second`` on the
    first two records; ``width`` doubles from each record's start. The caller checks
    the layout against the element accessors and keeps the owner alive."""
    stride = second.__array_interface__["data"][0] - first.__array_interface__["data"][0]
    return np.lib.stride_tricks.as_strided(first, shape=(n, width), strides=(stride, 8))
