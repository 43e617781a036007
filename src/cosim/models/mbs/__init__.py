"""Shared multibody helpers: spatial math, Pinocchio model builders, force elements,
integrators. Imports only numpy, pinocchio and numba (``jit``: the compiled hot paths)."""
