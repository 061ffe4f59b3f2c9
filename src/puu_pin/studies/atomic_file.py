"""Files that are written whole or not at all: a temporary name, renamed onto the target on close.

The sweep's chunk files, manifest and tables are written this way, so an interrupted run leaves a
file complete or absent, never half written.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import IO, Any


class AtomicFile:
    """Write ``.NAME.tmp-PID`` beside ``path``; rename it onto ``path`` only when closed cleanly.

    ``with AtomicFile(path, "w") as handle:``; on an exception the temporary file is removed and
    ``path`` keeps what it held.

    Args:
        path: The file to write.
        mode: A writing mode of :func:`open` (``"w"``, ``"wb"``).
        **kwargs: Further arguments of :func:`open` (``newline=""``).
    """

    def __init__(self, path: str | Path, mode: str, **kwargs: Any) -> None:
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        self.mode, self.kwargs = mode, kwargs

    def __enter__(self) -> IO[Any]:
        self.handle = open(self.tmp, self.mode, **self.kwargs)
        return self.handle

    def __exit__(self, kind, error, trace) -> None:
        self.handle.close()
        if kind is None:
            os.replace(self.tmp, self.path)
        else:
            self.tmp.unlink(missing_ok=True)
