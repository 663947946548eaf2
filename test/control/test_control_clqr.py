"""Clipped LQR: gains (23), closed loop (29), region of attraction (27), clipped law (28)."""

import numpy as np
import pytest

from regrasp_control.core.clqr import (
    ClippedLqr,
    closed_loop_eigenvalues,
    closed_loop_matrix,
    discrete_lqr_gains,
    lqr_gains,
    sampled_spectral_radius,
)
from regrasp_control.core.friction import G


def test_simulation_case_gains_and_eigenvalues():
    k = lqr_gains(0.156, [5e3, 1e2], 1.0)
    assert k == pytest.approx([70.71, 11.05], abs=0.01)
    assert closed_loop_matrix(0.156, k) == pytest.approx(
        np.array([[0, 1], [-453.27, -70.82]]), abs=0.01
    )
    assert closed_loop_eigenvalues(0.156, k) == pytest.approx([-63.71, -7.12], abs=0.01)


def test_experiment_case_gains_against_paper():
    k = lqr_gains(0.058, [5e4, 1e3], 1.0)
    assert k[0] == pytest.approx(223.6, abs=0.05)  # as printed
    assert k[1] == pytest.approx(32.03, abs=0.01)  # the paper prints 32.3
    assert abs(k[1] - 32.3) > 0.2
    # its fast pole cannot be realised by a 200 Hz loop, the discrete design can
    assert sampled_spectral_radius(0.058, k, 0.005) > 1.0
    kd = discrete_lqr_gains(0.058, [5e4, 1e3], 1.0, 0.005)
    assert sampled_spectral_radius(0.058, kd, 0.005) < 1.0


def test_discrete_gains_tend_to_continuous_for_short_periods():
    k = lqr_gains(0.156, [5e3, 1e2], 1.0)
    assert discrete_lqr_gains(0.156, [5e3, 1e2], 1.0, 1e-5) == pytest.approx(k, rel=2e-3)


@pytest.mark.parametrize(
    "mass, q, r, period",
    [
        (0.156, [5e3, 1e2], 1.0, 0.005),
        (0.058, [5e4, 1e3], 1.0, 0.005),
        (0.3, [10.0, 0.0], 0.5, 0.001),
    ],
)
def test_gains_are_python_controls(mass, q, r, period):
    """The scipy Riccati path gives python-control's lqr, c2d(zoh) + dlqr and its sampled loop."""
    import control

    from regrasp_control.core.clqr import joint_model, zero_order_hold

    A, B = joint_model(mass)
    Q, R = np.diag(q), r
    k, _, _ = control.lqr(A, B, Q, R, method="scipy")
    assert lqr_gains(mass, q, r) == pytest.approx(np.ravel(k), rel=1e-9)
    sysd = control.c2d(control.ss(A, B, np.eye(2), np.zeros((2, 1))), period, method="zoh")
    Ad, Bd = zero_order_hold(A, B, period)
    assert Ad == pytest.approx(sysd.A, abs=1e-12) and Bd == pytest.approx(sysd.B, abs=1e-12)
    kd, _, _ = control.dlqr(sysd.A, sysd.B, Q * period, R * period, method="scipy")
    assert discrete_lqr_gains(mass, q, r, period) == pytest.approx(np.ravel(kd), rel=1e-9)
    acl = sysd.A - sysd.B @ np.ravel(kd).reshape(1, 2)
    radius = max(abs(np.linalg.eigvals(acl)))
    assert sampled_spectral_radius(mass, np.ravel(kd), period) == pytest.approx(radius, rel=1e-12)


@pytest.mark.parametrize("q,r", [([0.0, 1.0], 1.0), ([1.0, -1.0], 1.0), ([1.0, 1.0], 0.0)])
def test_bad_weights_refused(q, r):
    with pytest.raises(ValueError):
        lqr_gains(0.156, q, r)


def make(k1=70.71, k2=11.05):
    return ClippedLqr(
        mass=0.156,
        k1=k1,
        k2=k2,
        y_goal=0.2,
        f_min=0.115,
        mu=0.85,
        nu=0.8,
        epsilon=0.005,
        max_normal_force=60.0,
    )


def test_optimal_force_and_region():
    c = make()
    assert c.optimal_force(0.2, 0.0) == pytest.approx(0.156 * G)
    for y, yd in [(0.3, 0.0), (0.25, -0.5), (0.21, -1.0), (0.19, 0.3)]:
        assert c.in_region(y, yd) == (c.optimal_force(y, yd) >= 0)
    f, clipped = c.force(0.3, 0.0)  # far above the goal at rest: outside the region
    assert clipped and f == 0.115
    f, clipped = c.force(0.21, -1.0)
    assert not clipped and f == pytest.approx(c.optimal_force(0.21, -1.0))


def test_normal_force_bounds():
    c = make()
    assert c.normal_force(1.0, -0.2) == pytest.approx(1.0 / 0.8)
    assert c.normal_force(1.0, 0.0) == pytest.approx(1.0 / 0.85)
    assert c.normal_force(1e4, -0.2) == 60.0
    assert c.normal_force(0.0, -0.2) == pytest.approx(0.115 / 0.8)


def test_non_positive_gain_refused():
    with pytest.raises(ValueError, match="gains"):
        make(k1=0.0)


def test_paper_fixed_dlqr_is_paper_fixed_with_the_sampled_gains():
    """paper_fixed_dlqr differs from paper_fixed in the cLQR's gains alone: the discrete-time LQR
    for the camera's period (60 Hz in the real file), which keeps the sampled slide stable where
    the continuous gains do not (spectral radius of the sampled loop below and above 1)."""
    import dataclasses
    import os

    from regrasp_common.config import load_config
    from regrasp_common.variants import PRESETS
    from regrasp_control.core.controller_params import ControllerParams
    from regrasp_control.core.state_machine import RegraspController

    fixed, dlqr = PRESETS["paper_fixed"], PRESETS["paper_fixed_dlqr"]
    assert dataclasses.replace(dlqr, name="paper_fixed", discrete_lqr=False) == fixed
    cfg = load_config(
        os.path.join(os.path.dirname(__file__), "..", "..", "config", "manipulator_h_real.yaml")
    )
    p = ControllerParams.from_config(cfg)
    assert p.object_period == pytest.approx(1.0 / 60.0)
    k_c = RegraspController(p, fixed).gains
    k_d = RegraspController(p, dlqr).gains
    assert k_d == pytest.approx(tuple(discrete_lqr_gains(p.mass, p.q, p.r, p.object_period)))
    assert k_c == pytest.approx(tuple(lqr_gains(p.mass, p.q, p.r)))

    def radius(k):  # the sampled double integrator y'' = -k.(y, y_dot)/m under zero-order hold
        T, m = p.object_period, p.mass
        a = np.array([[1.0, T], [0.0, 1.0]]) - np.outer([T * T / 2.0, T], k) / m
        return max(abs(np.linalg.eigvals(a)))

    assert radius(k_d) < 1.0 < radius(k_c)
