"""Fuzz the command line: every command, every value option, hostile values (tests/cli_fuzz_table.py).

Each argument list must end one of these ways, never with a traceback: success (0), a result the
command reports as not feasible (1: ``plan`` with no feasible candidate), or one line on stderr
with exit 2. A run still busy after :data:`BUDGET` seconds is interrupted as Ctrl-C would (it
was accepted); it must then end with exit 130 and one line. A seeded sample of the table keeps
the test near a minute (ten rows per command); the seed is fixed so a failure reproduces.
"""

import contextlib
import io
import random
import signal
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from cli_fuzz_table import BASE, HOSTILE, table

from puu_pin.cli.main import COMMANDS, SUBCOMMANDS, build_parser, main

BUDGET = 10
"""Seconds an accepted run may take before it is interrupted."""
PER_COMMAND = 10
"""Rows of the table run per command (of about 700 in all)."""


def _sample() -> list:
    rng = random.Random(13)
    rows = table()
    out = []
    for command in dict.fromkeys(r[0] for r in rows):
        mine = [r for r in rows if r[0] == command]
        out += rng.sample(mine, min(PER_COMMAND, len(mine)))
    return out


ROWS = _sample()


def _interrupt(signum, frame):
    raise KeyboardInterrupt


@pytest.mark.parametrize(
    ("command", "option", "cls", "argv"), ROWS, ids=[f"{r[0]} {r[1]} {r[2]}" for r in ROWS]
)
def test_every_command_succeeds_or_gives_one_line(tmp_path, monkeypatch, command, option, cls, argv):
    monkeypatch.chdir(tmp_path)  # an output given as a bare name lands here
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    out, err = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _interrupt)
    signal.alarm(BUDGET)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = main(argv)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    text = err.getvalue()
    lines = [line for line in text.strip().splitlines() if line.strip() and "%|" not in line]
    assert "Traceback" not in text, text
    if status == 0:
        return
    if status == 1:
        assert command == "plan", (status, text)
        return
    assert status in (2, 130), (status, text)
    assert len(lines) == 1, text
    assert lines[0].startswith(f"puu-pin {command}"), lines[0]


def test_the_sample_covers_every_command_and_most_classes():
    assert {r[0] for r in ROWS} == {r[0] for r in table()}
    assert {r[2] for r in ROWS} == set(HOSTILE)


def test_the_table_covers_every_registered_command():
    # The registry is the parser's: a command added to SUBCOMMANDS is fuzzed or this fails.
    parser = build_parser()
    registered = set(next(a for a in parser._actions if hasattr(a, "choices") and a.choices).choices)
    assert registered == set(COMMANDS) | {alias for c in SUBCOMMANDS for alias in c.aliases}
    assert set(BASE) == set(COMMANDS)
    assert {r[0] for r in table()} == set(COMMANDS) == {r[0] for r in ROWS}
