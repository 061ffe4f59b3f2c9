"""crocoddyl: the drilling feed as an optimal-control problem, the two welds enforced.

Usage: python examples/crocoddyl_feed.py

The drill tip goes 5 mm down its planned line (the drill axis at a tilted start pose) in 0.5 s,
with the three slider forces as the only actuation. crocoddyl 3.2 has no loop-closure contact model, so the
action model (``pin.constraintDynamics`` and its analytical derivatives) comes from
``puu_pin.interop.crocoddyl``; FDDP solves the problem. Prints the convergence, the closure
residual over the nodes and the final distance of the tip from the line.
"""

from __future__ import annotations

import sys

try:
    import crocoddyl  # noqa: F401 - only to say which extra is missing
except ImportError:
    sys.exit("this example needs crocoddyl: pip install 'puu_pin[interop]'")

import puu_pin
from puu_pin.interop.crocoddyl import FeedSolution, solve_feed

DEPTH = 0.005
"""Feed along the drill axis [m]."""

START = {"2R1T": {"alpha": 0.15, "beta": -0.1}, "3T": {"x": 0.01, "y": -0.005}}
"""Start pose at the home height: drill tilted by alpha, beta [rad] (2R1T) or shifted [m] (3T)."""


def run(mobility: str = "2R1T") -> FeedSolution:
    """Solve the feed for the paper's design with the given joint layout, from rest at START."""
    robot = puu_pin.load(mobility=mobility)
    start = robot.configuration(robot.ik(z=robot.design.home_height, **START[mobility]))
    return solve_feed(robot.mechanism, depth=DEPTH, start=start)


def main(argv: list[str]) -> int:
    """Solve and print the figures for both layouts."""
    for mobility in argv or ["2R1T", "3T"]:
        solution = run(mobility)
        print(
            f"{mobility}: FDDP converged {solution.converged} in {solution.iterations} iterations; "
            f"depth {solution.depth * 1e3:.6f} mm, distance from the line {solution.line_distance:.3g} m, "
            f"closure residual over the nodes {solution.closure_residual:.3g}, "
            f"peak slider force {abs(solution.us).max():.3g} N"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
