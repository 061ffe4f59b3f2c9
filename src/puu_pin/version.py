"""The installed version of puu_pin, read from the package metadata (set in pyproject.toml)."""

from importlib.metadata import version

__version__ = version("puu_pin")
