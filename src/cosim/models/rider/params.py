"""Rider parameter records loaded from the YAML files in ``params/`` (sources inside them)."""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass, field, replace
from importlib import resources

import yaml

#: libyaml's safe loader where PyYAML has it (the same documents, ~10x faster to parse)
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@functools.cache
def _parsed(name: str) -> dict:
    text = resources.files("cosim.models.rider").joinpath(f"params/{name}").read_text()
    return yaml.load(text, Loader=SAFE_LOADER)  # noqa: S506 - a safe loader


def load_yaml(name: str) -> dict:
    """One of the packaged parameter files, e.g. ``load_yaml("joints.yaml")`` (parsed
    once per process: the rider FMU and the controller's arm map both read them; a
    copy each call)."""
    return copy.deepcopy(_parsed(name))


@dataclass(frozen=True)
class JointSpec:
    """One anatomical joint between two segments; impedance in Nm/rad and Nms/rad."""

    name: str
    parent: str
    child: str
    dofs: tuple[str, ...]  #: ("z", "y", "x") spherical ZYX, or ("y",) revolute
    stiffness: float
    damping: float
    torque_limit: float = float("inf")  #: N m, defined-motion actuator saturation


@dataclass(frozen=True)
class WobbleSpec:
    """Wobbling mass of one segment type (params/wobbling.yaml)."""

    fraction: float  #: soft-tissue share of segment mass and inertia
    f: float  #: Hz, small-amplitude natural frequency on a fixed bone
    zeta: float  #: damping ratio


@dataclass(frozen=True)
class GripSpec:
    C_t: float  #: N/m
    D_t: float  #: N s/m
    C_r: float  #: N m/rad
    D_r: float  #: N m s/rad


@dataclass(frozen=True)
class SeatSpec:
    radius: float  #: m
    centre: tuple[float, float, float]  #: m, sphere centre in the pelvis frame
    C_z: float  #: N/m
    D_z: float  #: N s/m
    l_dt: float  #: m, damping ramp depth
    mu: float
    v_reg: float  #: m/s
    C_t: float  #: N/m, tangential bristle stiffness
    D_t: float  #: N s/m, tangential bristle damping
    #: m, half-extents of the buttocks' contact patch (fore-aft, lateral): roll and pitch
    #: resistance of the pelvis on the saddle (``contacts.seat_patch_moment``); 0: none
    patch_half_length: float = 0.0
    patch_half_width: float = 0.0


@dataclass(frozen=True)
class PegSpec:
    point_from_heel: float  #: fraction of foot length, contact point on the sole
    C_n: float
    D_n: float
    C_t: float
    D_t: float
    mu: float


@dataclass(frozen=True)
class RiderParams:
    """Every rider parameter apart from the anthropometry."""

    joints: tuple[JointSpec, ...]
    defined_motion: tuple[str, ...]
    integral_time: float  #: s
    wobble: dict[str, WobbleSpec]
    wobble_density: float
    exponents: dict[str, float]
    nl_ref: dict[str, float]  #: x_nl, v_nl, theta_nl, omega_nl
    grip: GripSpec
    seat: SeatSpec
    peg: PegSpec
    posture: dict[str, float]
    pelvis_pitch: float
    ports: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    tissue_exponent: float = 0.0  #: buttock tissue stiffness ~ strength^this


def load_params() -> RiderParams:
    """The packaged defaults."""
    j = load_yaml("joints.yaml")
    w = load_yaml("wobbling.yaml")
    c = load_yaml("contacts.yaml")
    p = load_yaml("posture.yaml")
    joints = tuple(
        JointSpec(
            name=n,
            parent=d["parent"],
            child=d["child"],
            dofs=tuple(d["dofs"]),
            stiffness=float(d["stiffness"]),
            damping=float(d["damping"]),
            torque_limit=float(d.get("torque_limit", float("inf"))),
        )
        for n, d in j["joints"].items()
    )
    grip = {k: v for k, v in c["grip"].items() if k != "point"}
    seat = dict(c["seat"])
    seat["centre"] = tuple(float(x) for x in seat["centre"])
    return RiderParams(
        joints=joints,
        defined_motion=tuple(j["defined_motion"]),
        integral_time=float(j["pid"]["integral_time"]),
        wobble={k: WobbleSpec(**v) for k, v in w["segments"].items()},
        wobble_density=float(w["density"]),
        exponents={k: float(v) for k, v in w["exponents"].items()},
        nl_ref={k: float(w[k]) for k in ("x_nl", "v_nl", "theta_nl", "omega_nl")},
        grip=GripSpec(**grip),
        seat=SeatSpec(**seat),
        peg=PegSpec(**c["peg"]),
        posture={k: float(v) for k, v in p["angles"].items()},
        pelvis_pitch=float(p["pelvis_pitch"]),
        ports={k: tuple(float(x) for x in v) for k, v in p["ports"].items()},
        tissue_exponent=float(j["strength"]["tissue_exponent"]),
    )


#: the joint groups of table 4 of the source paper: hand-arm system and trunk
ARM_JOINTS = ("shoulder_left", "shoulder_right", "elbow_left", "elbow_right", "wrist_left",
              "wrist_right")
TRUNK_JOINTS = ("lumbus", "thorax")


def scale_joint_impedance(params: RiderParams, arm_stiffness: float = 1.0,
                          arm_damping: float = 1.0, trunk_stiffness: float = 1.0,
                          trunk_damping: float = 1.0) -> RiderParams:
    """``params`` with the stiffness and damping of the arm joints (shoulders, elbows,
    wrists: :data:`ARM_JOINTS`) and of the trunk joints (lumbus, thorax:
    :data:`TRUNK_JOINTS`) multiplied by the given factors (1: table 4 as in
    params/joints.yaml). The defined-motion arm joints' PID gains follow (K_P =
    stiffness, K_D = damping, K_I = K_P / T_i), and ``strength`` multiplies on top."""
    factors = {"arm_stiffness": arm_stiffness, "arm_damping": arm_damping,
               "trunk_stiffness": trunk_stiffness, "trunk_damping": trunk_damping}
    for name, f in factors.items():
        if not f > 0:
            raise ValueError(f"{name} scale must be positive, got {f}")
    joints = []
    for j in params.joints:
        if j.name in ARM_JOINTS:
            j = replace(j, stiffness=j.stiffness * arm_stiffness,
                        damping=j.damping * arm_damping)
        elif j.name in TRUNK_JOINTS:
            j = replace(j, stiffness=j.stiffness * trunk_stiffness,
                        damping=j.damping * trunk_damping)
        joints.append(j)
    return replace(params, joints=tuple(joints))


def without_wobbling_masses(params: RiderParams) -> RiderParams:
    """The same rider with every wobbling mass fraction 0: the segments rigid with
    their whole mass (the body's mass and the skeleton's kinematics unchanged)."""
    return replace(params, wobble={k: replace(v, fraction=0.0)
                                   for k, v in params.wobble.items()})
