"""Road surface height along the centre-line: flat, ISO 8608 random profiles, bumps, ramps.

The surface is a longitudinal profile h(s) (m, along world z) of the centre-line arc
length s (m), the same across the road: a single-track vehicle's two tyres ride one
line. At a tyre contact of arc length s and track heading psi, the road height is h(s)
and the unit normal (world frame) is (-h'(s) cos psi, -h'(s) sin psi, 1) / sqrt(1 + h'^2).

ISO 8608 random profile (ISO 8608:2016; class levels in
``shared/reference/iso2631_iso8608.md``): one-sided displacement PSD
Gd(n) = Gd(n0) (n / n0)^-2, n0 = 0.1 cycles/m, Gd(n0) the geometric mean of the class
(A 16e-6 ... H 262144e-6 m^3). The profile is a sum of cosines on the frequency grid
n_k = k / P of a periodic profile of period P >= the track length, each with amplitude
sqrt(2 Gd(n_k) / P) and a seeded uniform random phase, for n_k in the band
(default the standard's 0.011-2.83 cycles/m), evaluated once by inverse FFT on a grid
of ``dx`` m and linearly interpolated at run time. A smooth ramp over ``fade_in`` m
from s = 0 lets a vehicle start on level ground.

Jump ramps (:class:`Feature` kinds 'takeoff' and 'landing', :func:`jump_geometry`): a
take-off ramp rises ``height`` H (m) over ``length`` L (m, along s) and leaves at the lip
angle theta: a concave circular arc of radius rho tangent to the level road at its start,
then a straight at slope tan(theta) up to the lip, then level at H (a table top);
rho = (L tan(theta) - H) cos(theta) / (1 - cos(theta)), so L tan(theta/2) <= H <=
L tan(theta) (the whole ramp an arc ... a straight wedge). A landing ramp is the mirror
image: from level it drops at the slope angle (the straight), then a concave arc into
level H lower. Heights and slopes are closed form, C1 everywhere but at the lip and at
the landing ramp's top edge (where a vehicle flies).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "ISO8608_GD_N0",
    "ISO8608_N0",
    "RoughnessParams",
    "Feature",
    "JumpGeometry",
    "RoadSurface",
    "iso8608_profile",
    "jump_geometry",
]

ISO8608_N0 = 0.1  # cycles/m, reference spatial frequency
#: Geometric-mean Gd(n0) (m^3) of the ISO 8608 classes (shared/reference/iso2631_iso8608.md).
ISO8608_GD_N0 = {
    "A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6,
    "E": 4096e-6, "F": 16384e-6, "G": 65536e-6, "H": 262144e-6,
}


@dataclass(frozen=True)
class RoughnessParams:
    """ISO 8608 random profile: ``road_class`` 'A'-'H' (or ``gd_n0`` in m^3 to override
    the class level), ``seed``, ``band`` (cycles/m), grid ``dx`` (m), ``fade_in`` (m)."""

    road_class: str = "C"
    seed: int = 0
    gd_n0: float | None = None
    band: tuple[float, float] = (0.011, 2.83)
    dx: float = 0.02
    fade_in: float = 10.0

    def __post_init__(self) -> None:
        if self.gd_n0 is None and self.road_class.upper() not in ISO8608_GD_N0:
            raise ValueError(f"ISO 8608 class must be one of A-H, got {self.road_class!r}")
        if not 0.0 < self.band[0] < self.band[1]:
            raise ValueError(f"band must be 0 < n_lo < n_hi (cycles/m), got {self.band}")
        if self.band[1] > 0.5 / self.dx:
            raise ValueError(f"band upper limit {self.band[1]} cycles/m is above the grid's "
                             f"Nyquist frequency {0.5 / self.dx} (dx = {self.dx} m)")

    @property
    def level(self) -> float:
        """Gd(n0) in m^3."""
        return self.gd_n0 if self.gd_n0 is not None else ISO8608_GD_N0[self.road_class.upper()]


def iso8608_profile(params: RoughnessParams, length: float) -> tuple[float, np.ndarray]:
    """Seeded ISO 8608 profile heights (m) on s = 0, dx, ... over one period >= length.

    Returns (dx, heights); the profile is periodic with period len(heights) * dx.
    """
    n_samples = 1 << max(10, math.ceil(math.log2(max(length, 1.0) / params.dx)))
    period = n_samples * params.dx
    k = np.arange(n_samples // 2 + 1)
    n = k / period
    lo, hi = params.band
    inband = (n >= lo) & (n <= hi)
    gd = np.zeros_like(n)
    gd[inband] = params.level * (n[inband] / ISO8608_N0) ** -2.0
    amp = np.sqrt(2.0 * gd / period)
    rng = np.random.default_rng(params.seed)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=n.size)
    # h(s_j) = sum_k amp_k cos(2 pi n_k s_j + phase_k) = Re(sum_k c_k e^{2 pi i k j / N})
    spec = amp * np.exp(1j * phase) * (n_samples / 2.0)
    spec[0] = 0.0
    heights = np.fft.irfft(spec, n=n_samples)
    return params.dx, heights


@dataclass(frozen=True)
class JumpGeometry:
    """A take-off ramp's closed-form shape (m, rad): ``height`` H, ``length`` L, lip
    angle ``angle`` theta, arc radius ``radius`` rho, where the arc ends along s
    (``arc_length`` u1 = rho sin(theta)) and its height there (``arc_height``
    h1 = rho (1 - cos(theta)))."""

    height: float
    length: float
    angle: float
    radius: float
    arc_length: float
    arc_height: float

    def profile(self, u: float) -> tuple[float, float]:
        """(h m, dh/ds) of the take-off ramp at u (m) from its start: 0 before it, the
        arc, the straight, then level at H from u = L on."""
        if u <= 0.0:
            return 0.0, 0.0
        if u < self.arc_length:
            r = math.sqrt(self.radius * self.radius - u * u)
            return self.radius - r, u / r
        if u < self.length:
            t = math.tan(self.angle)
            return self.arc_height + (u - self.arc_length) * t, t
        return self.height, 0.0


def jump_geometry(height: float, length: float, angle: float) -> JumpGeometry:
    """The take-off ramp rising ``height`` m over ``length`` m to a lip of slope angle
    ``angle`` (rad): arc radius rho = (L tan(theta) - H) cos(theta) / (1 - cos(theta)).
    Raises ValueError unless 0 < theta < 90 deg and L tan(theta/2) <= H <= L tan(theta)
    (an arc alone reaches the lip angle at the lowest height, a straight wedge at the
    highest)."""
    if not 0.0 < angle < 0.5 * math.pi:
        raise ValueError(f"jump ramp angle must be between 0 and 90 deg, got "
                         f"{math.degrees(angle):g} deg")
    if not (height > 0.0 and length > 0.0):
        raise ValueError(f"jump ramp height and length must be > 0 m, got {height} m, "
                         f"{length} m")
    lo, hi = length * math.tan(0.5 * angle), length * math.tan(angle)
    if not lo * (1.0 - 1e-12) <= height <= hi * (1.0 + 1e-12):
        raise ValueError(f"jump ramp of length {length:g} m and angle "
                         f"{math.degrees(angle):g} deg: height must be between "
                         f"{lo:.4g} m (a circular arc) and {hi:.4g} m (a straight wedge), "
                         f"got {height:g} m")
    c = math.cos(angle)
    rho = max(0.0, (length * math.tan(angle) - height) * c / (1.0 - c))
    u1 = min(rho * math.sin(angle), length)
    return JumpGeometry(height, length, angle, rho, u1, rho * (1.0 - c))


#: surface feature kinds
FEATURE_KINDS = ("bump", "ramp", "takeoff", "landing")


@dataclass(frozen=True)
class Feature:
    """A discrete surface feature along s, starting at arc length ``s`` (m):

    - 'bump': a (1 - cos) bump of ``height`` m over ``length`` m;
    - 'ramp': a linear rise of ``height`` m over ``length`` m, then level at the new
      height (negative heights are dips and drops);
    - 'takeoff': a jump's take-off ramp rising ``height`` m (> 0) over ``length`` m to a
      lip of slope angle ``angle`` (rad), then level at the new height
      (:func:`jump_geometry`);
    - 'landing': a landing ramp dropping ``height`` m (> 0) over ``length`` m, leaving
      the level at slope angle ``angle`` (rad): the take-off ramp's mirror image.
    """

    kind: str
    s: float
    length: float
    height: float
    angle: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in FEATURE_KINDS:
            raise ValueError(f"surface feature type must be one of "
                             f"{', '.join(FEATURE_KINDS)}; got {self.kind!r}")
        if not self.length > 0.0:
            raise ValueError(f"surface feature length must be > 0 m, got {self.length}")
        if self.kind in ("takeoff", "landing"):
            jump_geometry(self.height, self.length, self.angle)  # validates

    @property
    def jump(self) -> JumpGeometry | None:
        """The ramp shape of a 'takeoff' or 'landing' feature (else None)."""
        if self.kind in ("takeoff", "landing"):
            return jump_geometry(self.height, self.length, self.angle)
        return None


@dataclass
class RoadSurface:
    """Road height h(s) and slope h'(s): optional ISO 8608 roughness plus features."""

    length: float = 0.0
    roughness: RoughnessParams | None = None
    features: Sequence[Feature] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        self._h: list[float] = []
        self._dx = 1.0
        self._n = 0
        if self.roughness is not None:
            self._dx, h = iso8608_profile(self.roughness, self.length + 200.0)
            self._h = h.tolist()
            self._n = len(self._h)
            self._fade = self.roughness.fade_in
        self._features = [(FEATURE_KINDS.index(f.kind), f.s, f.s + f.length, f.length,
                            f.height, f.jump) for f in self.features]

    @property
    def is_flat(self) -> bool:
        return self._n == 0 and not self._features

    def height_slope(self, s: float) -> tuple[float, float]:
        """(h m, dh/ds 1) at centre-line arc length s (m)."""
        h = dh = 0.0
        if self._n:
            u = s / self._dx
            i0 = math.floor(u)
            t = u - i0
            i = i0 % self._n
            j = (i + 1) % self._n
            a, b = self._h[i], self._h[j]
            h = a + t * (b - a)
            dh = (b - a) / self._dx
            if self._fade > 0.0:
                if s <= 0.0:
                    h = dh = 0.0
                elif s < self._fade:
                    q = s / self._fade
                    w = q * q * (3.0 - 2.0 * q)
                    dw = 6.0 * q * (1.0 - q) / self._fade
                    dh = w * dh + dw * h
                    h = w * h
        for kind, s_a, s_b, length, height, jump in self._features:
            if s <= s_a:
                continue
            if kind == 0:  # bump
                if s < s_b:
                    arg = 2.0 * math.pi * (s - s_a) / length
                    h += 0.5 * height * (1.0 - math.cos(arg))
                    dh += math.pi * height / length * math.sin(arg)
            elif kind == 1:  # ramp
                if s < s_b:
                    h += height * (s - s_a) / length
                    dh += height / length
                else:
                    h += height
            elif kind == 2:  # takeoff
                a, b = jump.profile(s - s_a)
                h += a
                dh += b
            else:  # landing: the take-off shape mirrored in s, H lower at its end
                a, b = jump.profile(s_b - s)
                h += a - height
                dh -= b
        return h, dh

    def height_normal(self, s: float, psi: float) -> tuple[float, float, float, float]:
        """(z m, n_x, n_y, n_z): road height and unit normal (world) at arc length s (m)
        on a centre-line of heading psi (rad) there."""
        h, dh = self.height_slope(s)
        if dh == 0.0:
            return h, 0.0, 0.0, 1.0
        inv = 1.0 / math.sqrt(1.0 + dh * dh)
        return h, -dh * math.cos(psi) * inv, -dh * math.sin(psi) * inv, inv
