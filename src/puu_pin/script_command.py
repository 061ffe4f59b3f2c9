"""The command line of a child process that runs one file of the package, without the package.

A helper process that needs only the standard library and one third-party package (the figure
process needs matplotlib, the meshcat server meshcat) would pay for ``import puu_pin`` (Pinocchio,
about 0.6 s of CPU) and its subpackage's ``__init__`` (``puu_pin.viz``: another 0.9 s) if it
were started with ``python -m puu_pin....``. :func:`script_command` loads the file by its path
instead, as a module of its own name, and calls one of its functions.

Run as a script (``python path/file.py``), the file's folder would come first on ``sys.path``,
and a module there (``report/html.py``) would hide the standard library's module of that name;
``-P`` (Python 3.11) also keeps the working folder off ``sys.path``.

The lowest layer (standard library only), so that every layer may call it.
"""

from __future__ import annotations

import sys
from pathlib import Path


def script_command(path: str | Path, function: str, *args: str, unbuffered: bool = False) -> list[str]:
    """The command that loads the file ``path`` as a module and calls its ``function()``.

    Args:
        path: The Python file to run (loaded by path, as module ``puu_pin_<its stem>``).
        function: The name of the function of that module to call, without arguments.
        args: The child's ``sys.argv[1:]`` (its ``sys.argv[0]`` is ``"-c"``).
        unbuffered: Run Python with ``-u`` (a child whose lines the parent reads as they come).

    Returns:
        The argument list for :class:`subprocess.Popen`, with this interpreter.
    """
    path = Path(path)
    code = (
        "import importlib.util as u\n"
        f"spec = u.spec_from_file_location({'puu_pin_' + path.stem!r}, {str(path)!r})\n"
        "module = u.module_from_spec(spec)\n"
        "spec.loader.exec_module(module)\n"
        f"module.{function}()\n"
    )
    flags = (["-u"] if unbuffered else []) + (["-P"] if sys.version_info >= (3, 11) else [])
    return [sys.executable, *flags, "-c", code, *args]


__all__ = ["script_command"]
