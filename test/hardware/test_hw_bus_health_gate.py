"""Issue #28, the bus-health gate: the Dynamixel driver says whether its bus's recent health (failed
cycles, slow cycles) says it will last a flight, and the state machine releases no toss while it
does not: the release aborts into the safe hold with the bar still clamped."""

from __future__ import annotations

from regrasp_testing.hardware import emulated_core

from regrasp_hardware.dynamixel.bus import DynamixelCommError


class _Clock:
    def __init__(self):
        self.t = 1000.0

    def __call__(self):
        return self.t


def test_a_healthy_bus_is_flight_ready():
    with emulated_core() as (emu, core):
        assert core.flight_ready() == (False, "no bus cycle in the last 1 s")
        core.set_command([1.0, 1.0], now=0.0)
        for _ in range(5):
            assert core.cycle() is not None
        ready, why = core.flight_ready()
        assert ready and why == ""


def test_a_failed_cycle_makes_it_not_ready_for_the_window(monkeypatch):
    with emulated_core(health_window=0.5) as (emu, core):
        clock = _Clock()
        core.clock = clock
        core.set_command([1.0, 1.0], now=0.0)
        assert core.cycle() is not None
        assert core.flight_ready()[0]

        def no_answer(*a, **k):
            raise DynamixelCommError("no status packet")

        real = core.bus.read_state
        monkeypatch.setattr(core.bus, "read_state", no_answer)
        clock.t += 0.01
        assert core.cycle() is None  # one missed reply, not yet a fault (max_comm_failures 3)
        ready, why = core.flight_ready()
        assert not ready and "1 failed bus cycle(s) in the last 0.5 s" in why
        monkeypatch.setattr(core.bus, "read_state", real)
        for _ in range(3):
            clock.t += 0.1
            assert core.cycle() is not None
        assert not core.flight_ready()[0]  # the miss is still within the window
        clock.t += 0.5
        assert core.cycle() is not None
        assert core.flight_ready() == (True, "")


def test_a_slow_cycle_makes_it_not_ready():
    with emulated_core(health_max_latency=0.05) as (emu, core):
        clock = _Clock()
        core.clock = clock
        real = core.bus.read_state

        def slow(*a, **k):
            clock.t += 0.08  # the answer came 80 ms after the write
            return real(*a, **k)

        core.bus.read_state = slow
        core.set_command([1.0, 1.0], now=0.0)
        assert core.cycle() is not None
        ready, why = core.flight_ready()
        assert not ready and "80.0 ms > hardware.health_max_latency 50 ms" in why


def test_a_silent_bus_is_not_ready():
    with emulated_core() as (emu, core):
        core.set_command([1.0, 1.0], now=0.0)
        assert core.cycle() is not None
        emu.go_silent()
        for _ in range(3):
            core.cycle()
        ready, why = core.flight_ready()
        assert not ready and "fault" in why


def test_the_state_machine_releases_no_toss_under_a_veto():
    """On the 1-D plant: a veto set before the toss ends the regrasp at the release in ABORT, the
    bar clamped (not dropped, at most the hold's few mm from where it was); cleared, it
    succeeds."""
    from regrasp_bringup import model_runner as runner
    from regrasp_common.config import load_config
    from regrasp_control.core.state_machine import RegraspController

    cfg = load_config("config/sim_paper.yaml")
    real_init = RegraspController.__init__

    def vetoed(self, *a, **k):
        real_init(self, *a, **k)
        self.set_flight_veto("2 failed bus cycle(s) in the last 1 s")

    RegraspController.__init__ = vetoed
    try:
        res = runner.run_regrasp(cfg, controller="regrasp", seed=0)
    finally:
        RegraspController.__init__ = real_init
    assert not res.success
    assert res.outcome_phase == "ABORT", res.reason
    assert "toss not released" in res.reason and "2 failed bus cycle(s)" in res.reason
    assert abs(res.y_final - res.y0) < 0.005, (res.y_final, res.y0)  # still where it was held
    ok = runner.run_regrasp(cfg, controller="regrasp", seed=0)
    assert ok.success
