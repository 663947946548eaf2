"""A command's Ctrl-C inside an executor's callback (node_main.Interrupt): rclpy's EventsExecutor
swallows what a callback raises, so the signal is held off the spin and raised after it, once."""

from __future__ import annotations

import os
import signal

import pytest

from regrasp_common.node_main import INTERRUPT, Interrupt, spin_until


class _Executor:
    """spin_once runs one 'callback' that receives SIGINT and, like the EventsExecutor, swallows
    whatever it raises."""

    def __init__(self):
        self.swallowed = []
        self.spins = 0

    def spin_once(self, timeout_sec):
        self.spins += 1
        try:
            os.kill(os.getpid(), signal.SIGINT)  # delivered at the next bytecode: in here
            sum(range(1000))
        except BaseException as exc:  # noqa: BLE001 - the executor's behaviour
            self.swallowed.append(exc)


@pytest.fixture
def interrupt():
    """The process's one instance, as `regrasp` installs it; reset afterwards."""
    assert isinstance(INTERRUPT, Interrupt)
    old = signal.signal(signal.SIGINT, INTERRUPT)
    try:
        yield INTERRUPT
    finally:
        signal.signal(signal.SIGINT, old)
        INTERRUPT.signal, INTERRUPT.pending, INTERRUPT.deferring = None, False, 0


def test_a_signal_in_a_callback_is_raised_after_the_spin_once(interrupt):
    ex = _Executor()
    with pytest.raises(KeyboardInterrupt):
        interrupt.spin_once(ex, 0.01)
    assert ex.swallowed == [], "the callback saw the KeyboardInterrupt (the executor would eat it)"
    assert interrupt.signal == signal.SIGINT and bool(interrupt)
    # raised once: the clean-up's spins after it go on
    ex.spin_once = lambda timeout_sec: None
    interrupt.spin_once(ex, 0.01)
    assert interrupt, "the record of the signal (exit 130) stays"


def test_spin_until_ends_on_a_signal_in_a_callback(interrupt):
    ex = _Executor()
    with pytest.raises(KeyboardInterrupt):
        spin_until(ex, lambda: False, timeout_s=5.0)
    assert ex.spins == 1 and ex.swallowed == []


def test_outside_a_spin_the_signal_is_a_keyboardinterrupt_at_once(interrupt):
    with pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
        sum(range(1000))
    assert interrupt.signal == signal.SIGINT and not interrupt.pending


def test_a_ctrl_c_that_c_code_turned_into_another_error_is_exit_130(interrupt, monkeypatch):
    """A SIGINT inside an extension module's import can surface as ImportError or SystemError
    (seen with rclpy's at 0.3 s into `regrasp bringup`): the command still ends as interrupted,
    with no traceback; without a signal the same error is raised (a real fault)."""
    from regrasp_bringup import cli

    def failing_import(argv):
        raise ImportError("initialization of _rclpy_pybind11 raised unreported exception")

    monkeypatch.setattr(cli, "_main", failing_import)
    with pytest.raises(ImportError):
        cli.main(["bringup"])

    def interrupted_import(argv):
        interrupt.signal = signal.SIGINT  # the handler ran inside the C code
        raise ImportError("initialization of _rclpy_pybind11 raised unreported exception")

    monkeypatch.setattr(cli, "_main", interrupted_import)
    assert cli.main(["bringup"]) == cli.EXIT_INTERRUPTED
