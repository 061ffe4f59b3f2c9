"""The folder of puu_pin's disk caches (the bone's distance grids, the compile-ahead stamp).

Standard library only, so that the CLI can find it before it imports any layer (the compile-ahead
process of a study starts before the study's imports: :mod:`puu_pin.report.compile_ahead`).
"""

from __future__ import annotations

import os
from pathlib import Path

CACHE_ENV = "PUU_PIN_CACHE_DIR"
"""Environment variable naming the cache folder (``off`` or empty: no disk cache)."""


def cache_dir() -> Path | None:
    """The folder of the cached grids, or None when the disk cache is off."""
    value = os.environ.get(CACHE_ENV)
    if value is not None:
        return None if value.strip() in ("", "off") else Path(value).expanduser()
    base = os.environ.get("XDG_CACHE_HOME")
    if not base:
        try:
            base = str(Path.home() / ".cache")
        except RuntimeError:  # no home folder to be found: no disk cache
            return None
    return Path(base) / "puu_pin"


__all__ = ["CACHE_ENV", "cache_dir"]
