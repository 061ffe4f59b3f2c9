"""The interop layer: glue for tools outside puu_pin that is more than a few lines.

Its modules need the tool they are named after, so this package re-exports nothing: import the
module itself, e.g. ``from puu_pin.interop.crocoddyl import solve_feed`` (needs crocoddyl, in
the ``interop`` extra). ``import puu_pin`` never imports this package.
"""

__all__: list[str] = []
