"""The steer -> arm joint map from the real rider body on the real motorcycle (section 2.3).

For a steer angle the handlebar grips move with the steering assembly about the
steering axis. This builds the motorcycle model (its parameter set, at rest, upright),
places the rider body model in its riding posture on the motorcycle's ports (the same
inverse kinematics the rider body FMU uses at initialisation), then, for each steer
angle, moves the arm joints (shoulders, elbows, wrists; trunk and legs held) by
weighted damped least squares until both hand points reach the turned grips, warm
started from the neighbouring angle so the branch stays continuous. The result is
given as offsets from the posture at zero steer, in ``ARM_DOFS`` order, which is what
the rider body FMU's ``set.*`` inputs take with ``set_relative`` (its default).

Used by the controller FMU through ``arm_ik = cosim.models.control.rider_arm_ik:
rider_arm_ik`` and ``arm_ik_args = {gender: ..., stature: ..., mass: ...,
parameter_set: ...}``; the rider and motorcycle parameters must be those of the run.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np

from cosim.models.control.arm_ik import ARM_DOFS

log = logging.getLogger(__name__)

#: DLS weights: shoulders and elbows carry the motion, wrists follow less
_WEIGHTS = np.array([1.0 if n.startswith(("shoulder", "elbow")) else 0.3 for n in ARM_DOFS])


def motorcycle_ports(parameter_set: str = "sport_touring", lumped_rider: bool = False,
                     overrides: dict | None = None) -> Callable[[float], np.ndarray]:
    """Port kinematics (5, 13) rows saddle, grips, pegs: r (m), q (w x y z), v, w (world)
    of the motorcycle at rest, upright, with the steering at ``steer`` (rad, positive left)."""
    from cosim.models.motorcycle.interface import OutputEvaluator, initial_state
    from cosim.models.motorcycle.model import MotorcycleModel
    from cosim.models.motorcycle.params import load_parameters

    ov = dict(overrides or {})
    ov["lumped_rider"] = bool(lumped_rider)
    model = MotorcycleModel(load_parameters(parameter_set, ov))
    data = model.create_data()
    initial_state(model, data, 0.0)
    evaluator = OutputEvaluator(model)
    q_rest = data.q.copy()

    def ports(steer: float) -> np.ndarray:
        q = q_rest.copy()
        q[model.iq_steer] = steer
        data.q = q
        model.kinematics(data, data.q, data.v, data.z)
        return np.asarray(evaluator.ports(data)).reshape(5, 13)

    return ports


def rider_arm_ik(gender: str = "male", stature: float = 1.78, mass: float = 78.0,
                 parameter_set: str = "sport_touring", lumped_rider: bool = False,
                 overrides: dict | None = None) -> Callable[[float], list[float]]:
    """IK function steer (rad) -> ``ARM_DOFS`` offsets (rad) from the zero-steer posture."""
    from cosim.models.rider.body import PortKinematics, RiderBody, angles_from_q
    from cosim.models.rider.init import _dls, place_in_posture
    from cosim.models.rider.params import load_params, without_wobbling_masses

    ports = motorcycle_ports(parameter_set, lumped_rider, overrides)

    def kinematics(steer: float) -> PortKinematics:
        p = ports(steer)
        return PortKinematics(p[:, 0:3], p[:, 3:7], p[:, 7:10], p[:, 10:13])

    # kinematics only: the skeleton (the same joints, placements and coordinates; the
    # wobbling masses' joints follow them and carry nothing the IK reads), a 41-DOF
    # model whose Pinocchio data is small (the full body's takes ~0.15 s to allocate)
    body = RiderBody(gender=gender, stature=stature, mass=mass,
                     params=without_wobbling_masses(load_params()))
    place_in_posture(body, kinematics(0.0))
    rm = body.rm
    columns = [rm.dof_names.index(n) for n in ARM_DOFS]
    hands = (rm.seg_joint["hand_left"], rm.seg_joint["hand_right"])
    q_zero = body.q.copy()
    a_zero = angles_from_q(rm, q_zero)[columns]
    cache: dict[float, np.ndarray] = {0.0: q_zero}

    def solve(steer: float, q_start: np.ndarray) -> tuple[np.ndarray, float]:
        grips = ports(steer)[1:3, 0:3]
        targets = [(hands[k], rm.hand_point[k], grips[k]) for k in range(2)]
        return _dls(body, q_start.copy(), targets, list(ARM_DOFS), _WEIGHTS)

    def ik(steer: float) -> list[float]:
        nearest = min(cache, key=lambda s: abs(s - steer))
        q, err = cache[nearest], 0.0
        # walk from the nearest solved angle in small steps: stays on one IK branch
        n = max(1, int(np.ceil(abs(steer - nearest) / 0.02)))
        for s in np.linspace(nearest, steer, n + 1)[1:]:
            q, err = solve(float(s), q)
            cache[float(s)] = q
        if err > 5e-3:
            log.warning("arm IK at steer %.3f rad: hands %.1f mm from the grips", steer,
                        1e3 * err)
        return (angles_from_q(rm, q)[columns] - a_zero).tolist()

    return ik
