"""Contact laws: seat (eq. 4), grip (eq. 3), footpegs."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cosim.models.rider.contacts import (
    grip_forces,
    peg_forces,
    peg_forces_scalar,
    seat_force,
    seat_patch_moment,
)
from cosim.models.rider.params import load_params

P = load_params()
SEAT, GRIP, PEG = P.seat, P.grip, P.peg
H = 1e-3


def test_seat_one_sided_with_damping_ramp_and_compression_only() -> None:
    assert seat_force(SEAT, 0.002, -0.5, (0, 0), (0, 0), (0, 0), H)[:3] == (0.0, 0.0, 0.0)
    z = -0.002  # 2 mm penetration, inside the 5 mm damping ramp
    f_static = seat_force(SEAT, z, 0.0, (0, 0), (0, 0), (0, 0), 0.0)[2]
    assert f_static == pytest.approx(SEAT.C_z * 0.002)
    f_in = seat_force(SEAT, z, -0.1, (0, 0), (0, 0), (0, 0), 0.0)[2]
    assert f_in - f_static == pytest.approx(SEAT.D_z * 0.1 * 0.002 / SEAT.l_dt)
    f_deep = seat_force(SEAT, -0.01, -0.1, (0, 0), (0, 0), (0, 0), 0.0)[2]
    assert f_deep == pytest.approx(SEAT.C_z * 0.01 + SEAT.D_z * 0.1)  # ramp complete
    f_out = seat_force(SEAT, z, +0.1, (0, 0), (0, 0), (0, 0), 0.0)[2]
    assert f_out == pytest.approx(f_static)  # no damping while decompressing: no pull


def test_seat_friction_regularised_and_coulomb_when_sliding() -> None:
    z, N = -0.01, SEAT.C_z * 0.01
    # sliding far from the anchor: Coulomb limit against the motion
    fx, fy, fz, _, ax, _ = seat_force(SEAT, z, 0.0, (0.2, 0.0), (1.0, 0.0), (0.0, 0.0), 0.0)
    assert fz == pytest.approx(N)
    assert math.hypot(fx, fy) == pytest.approx(SEAT.mu * N)
    assert fx < 0.0
    assert SEAT.C_t * (0.2 - ax) == pytest.approx(SEAT.mu * N, rel=1e-9)  # anchor follows
    # below the limit: elastic bristle, creep at the regularised slip speed
    e = 0.5 * SEAT.mu * N / SEAT.C_t
    fx, _, _, _, ax, _ = seat_force(SEAT, z, 0.0, (e, 0.0), (0.0, 0.0), (0.0, 0.0), 1.0)
    assert fx == pytest.approx(-SEAT.C_t * e)
    u = ax / 1.0  # anchor slip speed over a 1 s step
    x = u / SEAT.v_reg
    assert SEAT.mu * N * x * (2 - x) == pytest.approx(SEAT.C_t * e, rel=1e-9)  # eq. 4


def _drop(spec, m: float, h: float, z_start: float, window: bool) -> float:
    """Rebound speed (m/s) of a mass m dropping at 1 m/s onto the seat law, semi-implicit
    Euler at step h; ``window`` False evaluates the law at the step start only."""
    z, v = z_start, -1.0
    for _ in range(int(0.5 / h)):
        fz = seat_force(spec, z, v, (0, 0), (0, 0), (0, 0), h if window else 0.0)[2]
        v += h * fz / m
        z += h * v
        if z > 0.01:
            break
    return v


def test_seat_onset_located_inside_the_step() -> None:
    """Elastic seat (D_z = 0), 0.3 kg at 1 m/s: omega h = 0.41 at 1 ms. With the onset
    located inside the step the rebound matches a 1 us reference for every onset phase;
    the point law evaluated at step starts is off by up to 2 % depending on the phase."""
    spec = dataclasses.replace(SEAT, D_z=0.0)
    ref = _drop(spec, 0.3, 1e-6, 0.0, True)
    assert ref == pytest.approx(1.0, abs=1e-3)  # elastic: no energy lost
    phases = np.linspace(0.0, 0.999, 9)  # touch-down after (1 - phase) of the first step
    located = [_drop(spec, 0.3, H, H * (1.0 - p), True) for p in phases]
    point = [_drop(spec, 0.3, H, H * (1.0 - p), False) for p in phases]
    err_located = np.abs(np.array(located) - ref).max()
    err_point = np.abs(np.array(point) - ref).max()
    assert err_located < 2e-3
    assert err_point > 5 * err_located


@pytest.mark.parametrize("phase", [0.0, 0.5, 0.999])
def test_seat_damped_impact_at_the_rider_step(phase: float) -> None:
    """A 50 kg mass at 1 m/s onto the damped seat: rebound and the 10 us reference agree
    within 2 % at the 1 ms step for any onset phase."""
    ref = _drop(SEAT, 50.0, 1e-5, 0.0, True)
    assert _drop(SEAT, 50.0, H, H * (1.0 - phase), True) == pytest.approx(ref, rel=0.02)


def test_grip_linear_spring_damper() -> None:
    dr = np.array([[0.001, -0.002, 0.003], [0.0, 0.0, 0.0]])
    dv = np.array([[0.1, 0.0, 0.0], [0.0, 0.0, 0.0]])
    th = 0.05
    c, s = math.cos(th), math.sin(th)
    R_rel = np.array([np.eye(3), [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]])
    dw = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]])
    f, t = grip_forces(GRIP, dr, dv, R_rel, dw)
    np.testing.assert_allclose(f[0], -GRIP.C_t * dr[0] - GRIP.D_t * dv[0])
    np.testing.assert_allclose(f[1], 0.0)
    gibbs = 2.0 * math.tan(0.5 * th)  # eq. 3 rotation: Gibbs vector, = th to O(th^3)
    np.testing.assert_allclose(t[1], [0.0, 0.0, -GRIP.C_r * gibbs - GRIP.D_r * 2.0], atol=1e-12)
    # the rotational offset is the rest orientation
    f, t = grip_forces(GRIP, dr * 0, dv * 0, R_rel @ R_rel.transpose(0, 2, 1), dw * 0)
    np.testing.assert_allclose(t, 0.0, atol=1e-12)


def test_peg_pushes_only_and_slips_at_mu() -> None:
    dr = np.array([[0.0, 0.0, 0.001], [0.002, 0.0, -0.001]])  # above / 1 mm into the peg
    f, anchor = peg_forces(PEG, dr, np.zeros((2, 3)), np.zeros((2, 2)))
    np.testing.assert_allclose(f[0], 0.0)
    N = PEG.C_n * 0.001
    assert f[1, 2] == pytest.approx(N)
    assert math.hypot(*f[1, :2]) == pytest.approx(min(PEG.mu * N, PEG.C_t * 0.002))
    assert f[1, 0] < 0.0
    # slipping moved the anchor so the spring alone gives the limited force
    assert PEG.C_t * (dr[1, 0] - anchor[1, 0]) == pytest.approx(-f[1, 0])


def test_peg_scalar_equals_vector_law() -> None:
    rng = np.random.default_rng(7)
    dr = rng.normal(scale=0.002, size=(2, 3))
    dv = rng.normal(scale=0.05, size=(2, 3))
    anchor = rng.normal(scale=0.001, size=(2, 2))
    f_vec, a_vec = peg_forces(PEG, dr, dv, anchor)
    rel = np.stack((dr, dv), axis=2).tolist()
    f_sc, a_sc = peg_forces_scalar(PEG, rel, anchor)
    np.testing.assert_allclose(f_sc, f_vec, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(a_sc, a_vec, rtol=1e-12, atol=1e-12)


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def test_seat_patch_moment_closed_forms():
    """Two supports at +-b carrying C_z / 2 each: a pelvis rolled by e about the saddle's
    x (saddle itself yawed and pitched) feels -C_z b_w^2 e about that axis (world: the
    saddle's x), pitch alike with b_l, a rate adds -D_z b^2 e'; nothing about the normal;
    each limited to N b (the patch edge)."""
    seat = load_params().seat
    bw, bl = seat.patch_half_width, seat.patch_half_length
    Rs = _rot(2, 0.7) @ _rot(1, 0.2)
    neutral = _rot(1, 0.2)  # the pelvis pitched forward in the riding posture
    roll = Rs @ _rot(0, 0.01) @ neutral
    M = seat_patch_moment(Rs, roll, neutral, np.zeros(3), 1e4, seat)
    np.testing.assert_allclose(M, -seat.C_z * bw**2 * 0.01 * Rs[:, 0], rtol=1e-9, atol=1e-12)
    pitch = Rs @ _rot(1, -0.02) @ neutral
    w = Rs[:, 1] * 0.5  # pitching at 0.5 rad/s
    M = seat_patch_moment(Rs, pitch, neutral, w, 1e4, seat)
    np.testing.assert_allclose(M, -(seat.C_z * -0.02 + seat.D_z * 0.5) * bl**2 * Rs[:, 1],
                               rtol=1e-9, atol=1e-12)  # fmt: skip
    yaw = Rs @ _rot(2, 0.3) @ neutral
    np.testing.assert_allclose(seat_patch_moment(Rs, yaw, neutral, np.zeros(3), 1e4, seat),
                               0.0, atol=1e-9)  # fmt: skip
    big = Rs @ _rot(0, 0.3) @ neutral  # C_z b^2 0.3 = 54 N m > N b = 300 N x 0.06 m
    M = seat_patch_moment(Rs, big, neutral, np.zeros(3), 300.0, seat)
    np.testing.assert_allclose(M, -300.0 * bw * Rs[:, 0], rtol=1e-9, atol=1e-12)
