"""A stop signal whose raise Python drops (it landed in a finalizer) still stops the command."""

import json
import signal

import pytest

from puu_pin import stop_signals
from puu_pin.cli import interrupts
from puu_pin.cli.main import main
from puu_pin.report import study as study_module
from puu_pin.stop_signals import Terminated

# The dropped exception is what is being tested: pytest's note that it was dropped is expected.
dropped = pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")


class _SignalInFinalizer:
    """Its finalizer runs the CLI's SIGTERM handler, as a signal landing in ``__del__`` would."""

    def __del__(self):
        interrupts._raise_terminated(signal.SIGTERM, None)  # Python prints "Exception ignored"


def _swallowed_then(build):
    def section(ctx):
        holder = _SignalInFinalizer()
        del holder  # the handler's Terminated is raised in the finalizer and dropped
        return build(ctx)

    return section


def test_noted_signals_are_raised_once_as_the_interrupt_python_would_raise():
    stop_signals.clear()
    stop_signals.raise_noted()  # nothing noted: nothing raised
    stop_signals.note(signal.SIGTERM)
    with pytest.raises(Terminated) as raised:
        stop_signals.raise_noted()
    assert raised.value.signum == signal.SIGTERM and stop_signals.noted() is None
    stop_signals.note(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt) as raised:
        stop_signals.raise_noted()
    assert not isinstance(raised.value, Terminated)
    stop_signals.raise_noted()  # raised once only


@dropped
def test_a_signal_dropped_in_a_finalizer_stops_the_study_at_the_next_section(tmp_path, monkeypatch, capsys):
    sections = dict(study_module.SECTIONS)
    chosen = [
        ("design", sections["design"]),
        ("assumptions", _swallowed_then(sections["assumptions"])),
        ("kinematics", sections["kinematics"]),
    ]
    monkeypatch.setattr(study_module, "SECTIONS", chosen)
    status = main(["study", "--out", str(tmp_path), "--quick", "--no-progress"])
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert status == 143, err
    assert err[-1] == "puu-pin study: interrupted"  # after Python's own "Exception ignored" lines
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["status"] == "interrupted"
    assert results["interrupted"]["finished_sections"] == ["design", "assumptions"]
    assert "not run: kinematics" in results["interrupted"]["reason"]
    assert stop_signals.noted() is None  # handled: nothing left for a later command


@dropped
def test_a_command_that_finishes_after_a_dropped_signal_exits_with_it(tmp_path, monkeypatch, capsys):
    sections = dict(study_module.SECTIONS)
    monkeypatch.setattr(study_module, "SECTIONS", [("design", _swallowed_then(sections["design"]))])
    status = main(["study", "--out", str(tmp_path), "--quick", "--no-progress"])
    assert status == 143
    assert capsys.readouterr().err.strip().splitlines()[-1] == "puu-pin study: interrupted"


def test_the_handlers_are_restored_and_the_notes_cleared_after_a_command(tmp_path):
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    stop_signals.note(signal.SIGTERM)  # left over from elsewhere: cleared on entry
    assert main(["info"]) == 0
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    assert stop_signals.noted() is None
