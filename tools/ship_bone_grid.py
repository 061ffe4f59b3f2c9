"""Write the default bone's distance grid into the package (``src/puu_pin/collision/data``).

Run after a change of what the grid's key holds (the package version, ``grid_cache.FORMAT``, the
grid's construction or the procedural femur), when tests/test_shipped_grid.py says the shipped
grid is not the default bone's: ``PYTHONPATH=src python tools/ship_bone_grid.py``.
"""

from __future__ import annotations

from puu_pin.collision import load_bone
from puu_pin.collision.grid_cache import SHIPPED_GRIDS, write_shipped_grid


def main() -> None:
    """Write the file and say its size."""
    path = write_shipped_grid(load_bone().mesh, SHIPPED_GRIDS)
    print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")


if __name__ == "__main__":
    main()
