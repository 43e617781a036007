"""Typed parameter records of the motorcycle and their YAML parameter sets.

All geometry is given in the *reference frame* of the design configuration: the
machine upright, steer zero, suspension at its design (static, loaded) position, origin
at the rear tyre contact point on the ground, x forward, y left, z up (ISO 8855). Masses
in kg, lengths in m, inertia tensors in kg m^2 about the body's centre of mass in the
reference axes (matrix entries, ``Ixz = -integral(x z dm)``).

Parameter sets live in ``params/<name>.yaml`` inside this package; every value carries
its source there. :func:`load_parameters` reads a set and applies dotted-key overrides
(``{"front_tyre.relaxation_length": 0.2}``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

PARAMS_DIR = Path(__file__).with_name("params")

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Body:
    """A rigid body: ``mass`` (kg), ``com`` (m, reference frame) and ``inertia`` =
    (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) (kg m^2, about the CoM, reference axes)."""

    mass: float = 0.0
    com: Vec3 = (0.0, 0.0, 0.0)
    inertia: tuple[float, float, float, float, float, float] = (0.0,) * 6


@dataclass(frozen=True)
class Wheel:
    """A wheel: ``mass`` (kg), spin inertia ``I_spin`` and diametral inertia
    ``I_diam`` (kg m^2), both about its centre."""

    mass: float = 0.0
    I_spin: float = 0.0
    I_diam: float = 0.0


@dataclass(frozen=True)
class Geometry:
    """Design-configuration geometry (m, rad).

    ``wheelbase``: rear to front contact point distance; ``trail``: front contact point
    behind the steering axis' ground intercept (normal trail measured along the ground);
    ``caster``: steering axis tilt from the vertical (rad, top of the axis rearward);
    ``swingarm_pivot``: (x, z) of the rear suspension pivot (the rear axle is at
    (0, rear radius)).
    """

    wheelbase: float
    trail: float
    caster: float
    swingarm_pivot: tuple[float, float] = (0.5, 0.35)


@dataclass(frozen=True)
class Suspension:
    """Linear suspension at the wheel: ``k`` (N/m wheel rate), ``c`` (N s/m),
    ``sag`` (m, design static travel; the spring preload is set so that the static
    equilibrium lies at it), ``travel_max`` (m), ``k_stop`` (N/m), ``locked`` (no
    joint at all: the travel stays at the design value)."""

    k: float = 2.0e4
    c: float = 1.5e3
    sag: float = 0.03
    travel_max: float = 0.12
    k_stop: float = 5.0e5
    locked: bool = False


@dataclass(frozen=True)
class Tyre:
    """Toroidal tyre: geometry, carcass and slip characteristics.

    ``radius`` (m, unloaded outer radius in the wheel plane), ``crown_radius`` (m,
    cross-section radius; 0 is a knife edge), ``k_radial`` (N/m), ``c_radial`` (N s/m),
    ``model`` ('magic', 'linear' or 'none' for a frictionless tyre), normalised
    stiffnesses per unit load (cornering ``C_alpha`` 1/rad, camber ``C_gamma`` 1/rad,
    longitudinal slip ``C_kappa`` 1/1), ``mu`` friction coefficient, Magic-Formula shape
    factors ``C_y``, ``E_y``, ``C_x``, ``E_x`` (camber is added inside the lateral
    formula's arctan, motorcycle form), relaxation lengths ``relaxation_length``
    (lateral) and ``relaxation_length_x`` (m, 0: no transient), pneumatic trail
    ``trail_pneumatic`` (m), twisting-torque coefficient ``C_twist`` (m/rad),
    ``rolling_resistance`` (1), ``v_min`` (m/s, slip regularisation speed).
    """

    radius: float = 0.3
    crown_radius: float = 0.0
    k_radial: float = 1.5e5
    c_radial: float = 200.0
    model: str = "magic"
    C_alpha: float = 12.0
    C_gamma: float = 1.0
    C_kappa: float = 15.0
    mu: float = 1.2
    C_y: float = 1.3
    E_y: float = -1.0
    C_x: float = 1.6
    E_x: float = 0.0
    relaxation_length: float = 0.2
    relaxation_length_x: float = 0.1
    trail_pneumatic: float = 0.0
    C_twist: float = 0.0
    rolling_resistance: float = 0.0
    v_min: float = 0.5


@dataclass(frozen=True)
class Aero:
    """Aerodynamics: ``rho`` (kg/m^3), ``CdA`` and ``ClA`` (m^2, lift positive up),
    ``centre`` (m, reference frame) where drag and lift act."""

    rho: float = 1.2
    CdA: float = 0.0
    ClA: float = 0.0
    centre: Vec3 = (0.7, 0.0, 0.8)


@dataclass(frozen=True)
class Ports:
    """Rider interface points (m, reference frame): ``saddle`` and pegs on the main
    frame, grips on the steering assembly."""

    saddle: Vec3 = (0.55, 0.0, 0.8)
    grip_left: Vec3 = (1.0, 0.3, 1.0)
    grip_right: Vec3 = (1.0, -0.3, 1.0)
    peg_left: Vec3 = (0.45, 0.2, 0.35)
    peg_right: Vec3 = (0.45, -0.2, 0.35)


@dataclass(frozen=True)
class MotorcycleParams:
    """A full motorcycle parameter set (see the module docstring for frames).

    Bodies: ``main_frame`` (floating; engine, tank, ...), ``rider`` (lumped rigid rider,
    added to the main frame when ``lumped_rider``), ``swingarm``, ``steering``
    (steering assembly: upper fork, handlebar), ``fork_slider`` (lower fork, sprung by
    the front suspension), the two wheels. ``steering_damper`` (N m s/rad), ``g``
    (m/s^2).
    """

    name: str
    geometry: Geometry
    main_frame: Body
    swingarm: Body
    steering: Body
    fork_slider: Body
    rear_wheel: Wheel
    front_wheel: Wheel
    rear_tyre: Tyre
    front_tyre: Tyre
    rider: Body = field(default_factory=Body)
    lumped_rider: bool = False
    front_suspension: Suspension = field(default_factory=Suspension)
    rear_suspension: Suspension = field(default_factory=Suspension)
    steering_damper: float = 0.0
    aero: Aero = field(default_factory=Aero)
    ports: Ports = field(default_factory=Ports)
    g: float = 9.81

    # derived geometry -------------------------------------------------------------
    @property
    def steer_axis(self) -> Vec3:
        """Unit vector of the steering axis (reference frame), pointing up and back."""
        lam = self.geometry.caster
        return (-math.sin(lam), 0.0, math.cos(lam))

    @property
    def rear_axle(self) -> Vec3:
        """Rear wheel centre (m, reference frame)."""
        return (0.0, 0.0, self.rear_tyre.radius)

    @property
    def front_axle(self) -> Vec3:
        """Front wheel centre (m, reference frame)."""
        return (self.geometry.wheelbase, 0.0, self.front_tyre.radius)

    @property
    def steer_point(self) -> Vec3:
        """Ground intercept of the steering axis (m, reference frame)."""
        return (self.geometry.wheelbase + self.geometry.trail, 0.0, 0.0)


_RECORDS: dict[str, type] = {
    "geometry": Geometry,
    "main_frame": Body,
    "rider": Body,
    "swingarm": Body,
    "steering": Body,
    "fork_slider": Body,
    "rear_wheel": Wheel,
    "front_wheel": Wheel,
    "rear_tyre": Tyre,
    "front_tyre": Tyre,
    "front_suspension": Suspension,
    "rear_suspension": Suspension,
    "aero": Aero,
    "ports": Ports,
}


def _strip_sources(node: Any) -> Any:
    """Drop ``source``/``note`` keys (documentation next to the values)."""
    if isinstance(node, dict):
        return {k: _strip_sources(v) for k, v in node.items() if k not in ("source", "note")}
    return node


def _tupleize(value: Any) -> Any:
    return tuple(float(x) for x in value) if isinstance(value, list) else value


def _make(cls: type, data: dict[str, Any], where: str) -> Any:
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ValueError(f"{where}: unknown parameter(s) {unknown}; expected {sorted(names)}")
    kinds = {f.name: f.type for f in dataclasses.fields(cls)}
    out = {}
    for k, v in data.items():
        v = _tupleize(v)
        if kinds[k] in ("float", float) and isinstance(v, (str, int)) and not isinstance(v, bool):
            v = float(v)  # YAML 1.1 reads "1.0e8" as a string
        out[k] = v
    return cls(**out)


def available_sets() -> list[str]:
    """Names of the parameter sets shipped with the package."""
    return sorted(p.stem for p in PARAMS_DIR.glob("*.yaml"))


def parameters_from_dict(data: dict[str, Any], overrides: dict[str, Any] | None = None,
                         where: str = "parameters") -> MotorcycleParams:
    """Build a :class:`MotorcycleParams` from a nested dict (YAML layout), applying
    dotted-key ``overrides`` such as ``{"rear_tyre.C_alpha": 10.0, "lumped_rider": True}``."""
    data = _strip_sources(data)
    for key, value in (overrides or {}).items():
        node = data
        parts = key.split(".")
        for part in parts[:-1]:
            if part not in node or not isinstance(node[part], dict):
                node[part] = {}
            node = node[part]
        node[parts[-1]] = value
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        if key in _RECORDS:
            kwargs[key] = _make(_RECORDS[key], value or {}, f"{where}: {key}")
        else:
            kwargs[key] = value
    return _make(MotorcycleParams, kwargs, where)


def load_parameters(name_or_path: str, overrides: dict[str, Any] | None = None
                    ) -> MotorcycleParams:
    """Load a parameter set by name (``whipple``, ``sharp1971``, ``sport_touring``) or
    from a YAML file path, with dotted-key ``overrides``."""
    path = Path(name_or_path)
    if not path.suffix:
        path = PARAMS_DIR / f"{name_or_path}.yaml"
    if not path.exists():
        raise FileNotFoundError(
            f"motorcycle parameter set {name_or_path!r} not found; shipped sets: "
            f"{available_sets()}")
    with open(path, encoding="utf-8") as fh:
        # libyaml's safe loader where PyYAML has it: the same document, parsed ~8x faster
        # (the motorcycle FMU and the controller's arm map each read the set at set-up)
        data = yaml.load(fh, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))  # noqa: S506
    return parameters_from_dict(data, overrides, where=str(path))
