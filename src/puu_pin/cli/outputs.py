"""Output paths of the ``puu-pin`` commands, checked before any work starts.

Every command names its outputs with the same options: ``--out DIR`` (a folder), ``--csv FILE``
and ``--export FILE`` (files). :func:`check_outputs` looks at each one given, before the design is
even built: a path inside a system folder (``/`` itself, ``/proc``, ``/sys``, ``/dev``, ``/etc``,
``/usr``, ...), a file where a folder is wanted or the reverse, a parent that is a file, or a place
that cannot be written is an :class:`~puu_pin.exceptions.OutputPathError` naming the option, the
path and the reason (an :class:`~puu_pin.exceptions.OutputDirectoryError` for a folder), which
the command line prints as one line with exit status 2. Nothing is
created by the check: missing folders are created later by the command, as before, when the
nearest existing folder above them is writable.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from puu_pin.exceptions import OutputDirectoryError, OutputPathError

OUTPUT_OPTIONS: dict[str, tuple[str, str]] = {
    "out": ("--out", "folder"),
    "csv": ("--csv", "file"),
    "export": ("--export", "file"),
    "plot": ("--plot", "file"),
}
"""Destination in ``args`` -> (option as typed, ``"folder"`` or ``"file"``)."""

SYSTEM_FOLDERS: tuple[str, ...] = (
    "/proc",
    "/sys",
    "/dev",
    "/etc",
    "/usr",
    "/bin",
    "/sbin",
    "/lib",
    "/lib32",
    "/lib64",
    "/boot",
)
"""Folders no output goes into (nor into ``/`` itself): the system's, never a user's results."""


def _system_folder(path: Path) -> str | None:
    """The system folder that holds ``path`` (resolved), or None."""
    if path == Path("/"):
        return "/"
    for folder in SYSTEM_FOLDERS:
        if path == Path(folder) or Path(folder) in path.parents:
            return folder
    return None


def _writable(folder: Path) -> str | None:
    """Why files cannot be created in the existing folder ``folder``, or None when they can.

    ``os.access`` is not enough (it says yes to root on a read-only file system), so an anonymous
    temporary file is opened there and closed at once: it never gets a name.
    """
    if not os.access(folder, os.W_OK | os.X_OK):
        return "permission denied"
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        return error.strerror or str(error)
    return None


def check_output(path: str | Path, option: str, kind: str) -> Path:
    """:func:`check_path`, with a folder's problems as :class:`OutputDirectoryError` (its wording)."""
    try:
        return check_path(path, option, kind)
    except OutputPathError as error:
        if kind != "folder":
            raise
        raise OutputDirectoryError(path, f"{error.reason} ({option})") from None


def check_path(path: str | Path, option: str, kind: str) -> Path:
    """Check that ``path`` can receive the output ``kind`` (``"folder"`` or ``"file"``) of ``option``.

    Returns:
        The path, unchanged, as a :class:`~pathlib.Path`.

    Raises:
        OutputPathError: Naming the option, the path and the reason.
    """
    given = Path(path)
    if str(path).strip() == "":
        raise OutputPathError(option, path, "an empty path")
    resolved = Path(os.path.abspath(given.expanduser()))
    try:
        resolved = resolved.resolve()
    except (OSError, RuntimeError):  # a symlink loop: reported below as it stands
        pass
    system = _system_folder(resolved)
    if system is not None:
        where = "the root folder" if system == "/" else f"the system folder {system}"
        raise OutputPathError(option, path, f"it is {where}; choose a folder of your own")
    if resolved.exists():
        if kind == "folder" and not resolved.is_dir():
            raise OutputPathError(option, path, "it is a file, and a folder is wanted")
        if kind == "file" and resolved.is_dir():
            raise OutputPathError(option, path, "it is a folder, and a file is wanted")
    existing = resolved if resolved.is_dir() else resolved.parent
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise OutputPathError(option, path, f"{str(existing)!r} is a file, not a folder")
    reason = _writable(existing)
    if reason is not None:
        raise OutputPathError(option, path, f"cannot write in {str(existing)!r}: {reason}")
    return given


def check_outputs(args: argparse.Namespace) -> None:
    """:func:`check_output` on every output option of :data:`OUTPUT_OPTIONS` present in ``args``."""
    for dest, (option, kind) in OUTPUT_OPTIONS.items():
        value = getattr(args, dest, None)
        if value is not None:
            check_output(value, option, kind)
