"""Velocity-dependent preview sensor (source paper, section 2.3, eq. 5 and figure 6).

The preview point lies ahead of the vehicle on the centre-line at

    s_preview = s + s0 + t_preview * ds/dt                         (paper eq. 5)

with s the arc length of the vehicle's closest centre-line point, s0 (m) a fixed
look-ahead, t_preview (s) the preview time (1 s in the paper) and
ds/dt = v cos(psi_v - psi_track(s)) / (1 - kappa(s) d), the rate of the vehicle's
projection along the centre-line (v forward speed, d lateral offset); it is
v on the centre-line with the vehicle aligned. The look-ahead distance is
L = s_preview - s.

Outputs at the preview point (errors are target minus actual; positive errors ask the
rider to go left):

- heading error: psi_track(s_preview) - psi_vehicle, wrapped to (-pi, pi];
- curvature: kappa(s_preview) (1/m, positive turning left), for the feed-forward;
- lateral error, one of two definitions (``PreviewParams.lateral_mode``):

  ``"predicted"`` (default): minus the lateral offset the vehicle would have after L
  if it kept its offset and heading relative to the centre-line,
  ``-(d + L sin(psi_v - psi_track(s)))``. It is zero on the centre-line in a
  steady turn, so an integrator on it does not pull the path off the centre-line.

  ``"sensor"``: the track point at s_preview relative to a sensor point fixed to the
  vehicle at L straight ahead, along the vehicle's left axis. This is the
  vehicle-fixed sensor of figure 6; in a steady turn on the centre-line it reads
  about kappa L^2 / 2 (2.25 m at 15 m/s on a 50 m radius), so with an integrator the
  rider cuts the corner by about that much. Kept for comparison.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from cosim.models.road import kernels as kn
from cosim.models.road.geometry import Centreline
from cosim.models.road.kernels import wrap_angle
from cosim.models.road.projection import ProjectionParams, project

__all__ = ["PreviewParams", "PreviewReading", "PreviewSensor", "wrap_angle"]


@dataclass(frozen=True)
class PreviewParams:
    """Preview sensor: ``t_preview`` (s, paper: 1 s), ``s0`` (m, fixed look-ahead),
    ``lateral_mode`` ('predicted' or 'sensor', see the module text)."""

    t_preview: float = 1.0
    s0: float = 0.0
    lateral_mode: str = "predicted"

    def __post_init__(self) -> None:
        if self.lateral_mode not in ("predicted", "sensor"):
            raise ValueError(f"lateral_mode must be 'predicted' or 'sensor', got "
                             f"{self.lateral_mode!r}")
        if self.t_preview < 0.0:
            raise ValueError(f"t_preview must be >= 0 s, got {self.t_preview}")


class PreviewReading(NamedTuple):
    """One sensor reading. ``s`` (m), ``lateral_offset`` (m, positive left),
    ``s_dot`` (m/s), ``s_preview`` (m), ``lateral_error`` (m), ``heading_error`` (rad),
    ``curvature`` (1/m) at the preview point, ``track_heading`` (rad) at s."""

    s: float
    lateral_offset: float
    s_dot: float
    s_preview: float
    lateral_error: float
    heading_error: float
    curvature: float
    track_heading: float


class PreviewSensor:
    """Preview sensor on a centre-line; keeps the last s as the warm start. A reading
    from a warm start that stands is one compiled call (:func:`.kernels.warm_preview`);
    otherwise the closest point comes from :func:`.projection.project`'s searches."""

    def __init__(self, track: Centreline, params: PreviewParams | None = None,
                 projection: ProjectionParams | None = None):
        self.track = track
        self.projection = projection if projection is not None else ProjectionParams()
        self.params = params if params is not None else PreviewParams()
        self.s_last: float | None = None
        self._reading = np.zeros(len(PreviewReading._fields))

    @property
    def params(self) -> PreviewParams:
        """The preview's settings (may be replaced between readings)."""
        return self._params

    @params.setter
    def params(self, value: PreviewParams) -> None:
        self._params = value
        C = self.projection.settings.copy()
        C[kn.C_S0], C[kn.C_T_PREVIEW] = value.s0, value.t_preview
        C[kn.C_SENSOR_MODE] = 0.0 if value.lateral_mode == "predicted" else 1.0
        self._settings = C

    def reset(self, s: float | None = None) -> None:
        """Forget (or set) the warm start (m)."""
        self.s_last = s

    def measure(self, x: float, y: float, heading: float, speed: float) -> PreviewReading:
        """Reading for the vehicle reference point (x, y) (m, world), heading (rad about
        world z) and forward speed (m/s)."""
        arrays, C, out = self.track.arrays, self._settings, self._reading
        if self.s_last is None or not kn.warm_preview(*arrays, x, y, heading, speed,
                                                      self.s_last, C, out):
            pr = project(self.track, x, y, self.s_last, self.projection)
            kn.preview_at(*arrays, x, y, heading, speed, pr.s, pr.d, pr.psi, pr.kappa, C, out)
        reading = PreviewReading(*out.tolist())
        self.s_last = reading.s
        return reading
