"""The 1-D hybrid plant: sticking, sliding, free flight, exact integration."""

import math

import pytest

from regrasp_control.core.friction import G
from regrasp_sim.hybrid_plant import HybridPlant, PlantParams

P = PlantParams(mass=0.156, length=0.4, mu=0.85, nu=0.8, epsilon=0.005, max_accel=150.0)


def run(plant, a, f_n, t, dt=1e-3):
    for _ in range(int(round(t / dt))):
        plant.step(a, f_n, dt)
    return plant.s


def test_static_friction_holds_at_rest_and_while_accelerating():
    p = HybridPlant(P, y0=0.1)
    s = run(p, 0.0, 0.156 * G / 0.85 * 1.01, 0.5)
    assert s.stuck and s.y == 0.1
    s = run(p, 10.0, 0.156 * (G + 10.0) / 0.85 * 1.01, 0.2)
    assert s.stuck and s.y == 0.1 and s.v_w == pytest.approx(2.0)


def test_slides_out_when_normal_force_too_small():
    p = HybridPlant(P, y0=0.1)
    s = run(p, 0.0, 0.156 * G / 0.85 * 0.9, 0.05)
    assert not s.stuck and s.y < 0.1 and s.y_dot < 0


def test_free_fall_with_zero_force_is_exact_parabola():
    p = HybridPlant(P, y0=0.3)
    s = run(
        p, 0.0, 0.0, 0.2, dt=1e-2
    )  # a coarse step: constant accelerations are integrated exactly
    assert s.y == pytest.approx(0.3 - 0.5 * G * 0.2**2, abs=1e-9)
    assert s.y_dot == pytest.approx(-G * 0.2, abs=1e-9)  # the band exit nudges by eps*1e-9


def test_sliding_bar_decelerates_and_sticks_without_drift():
    p = HybridPlant(P, y0=0.3)
    p.s.stuck = False
    p.s.y_dot = -0.5
    f_n = 3.0  # nu f_N = 2.4 N > m g: decelerates
    s = run(p, 0.0, f_n, 0.5)
    assert s.stuck and s.y_dot == 0.0
    decel = 0.8 * f_n / 0.156 - G
    assert 0.3 - s.y == pytest.approx(0.5**2 / (2 * decel), abs=1e-4)
    y_stop = s.y
    run(p, 0.0, f_n, 0.5)
    assert p.s.y == y_stop  # no creep at rest
    assert p.max_positive_work <= 0.0 and p.friction_work < 0.0


def test_step_size_does_not_change_the_stop_point():
    stops = []
    for dt in (1e-4, 1e-3):
        p = HybridPlant(P, y0=0.3)
        p.s.stuck = False
        p.s.y_dot = -0.5
        stops.append(run(p, 0.0, 3.0, 0.3, dt=dt).y)
    assert stops[0] == pytest.approx(stops[1], abs=2e-6)


def test_leaving_the_bar_is_a_drop():
    p = HybridPlant(P, y0=0.01)
    s = run(p, 0.0, 0.0, 0.2)
    assert s.dropped


@pytest.mark.parametrize("kw", [dict(mass=-0.1), dict(mu=0.5, nu=0.8), dict(epsilon=math.nan)])
def test_bad_plant_params_refused(kw):
    args = dict(mass=0.156, length=0.4, mu=0.85, nu=0.8, epsilon=0.005, max_accel=150.0)
    args.update(kw)
    with pytest.raises(ValueError):
        PlantParams(**args)


def test_negative_normal_force_refused():
    with pytest.raises(ValueError, match="press"):
        HybridPlant(P, y0=0.1).step(0.0, -1.0, 1e-3)


def test_the_nu_the_bar_slid_under_holds_the_friction_profile():
    """The truth an estimate of nu/m is judged on (HybridPlant.slid_nu): nu itself on a uniform
    bar; on one whose friction varies along it, the profile where it slid, not the nominal nu."""
    from regrasp_common.imperfections import BarSurface

    def slide(surface, y0=0.3):
        p = HybridPlant(P, y0=y0, surface=surface)
        assert p.slid_nu == P.nu  # nothing slid yet: the nominal
        p.s.stuck, p.s.y_dot = False, -0.5
        run(p, 0.0, 3.0, 0.5)
        assert p.s.stuck and p.normal_impulse > 0.0
        return p, y0 - p.s.y

    p, _ = slide(None)
    assert p.slid_nu == pytest.approx(P.nu, rel=1e-12)
    # the friction's peak (1 + 0.1) at y = 0.3: a slide of a few cm there sees about 1.1 nu
    wavelength = 0.4
    peak = BarSurface(
        variation=0.1, wavelength=wavelength, phase=math.pi / 2 - 2 * math.pi * 0.3 / wavelength
    )
    p, travel = slide(peak)
    assert 0.0 < travel < 0.05
    assert 1.09 * P.nu < p.slid_nu <= 1.1 * P.nu
    assert p.mu_at(0.3) == pytest.approx(1.1 * P.mu)
