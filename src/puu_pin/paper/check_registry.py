"""The registry of the paper checks: :data:`CHECKS` in report order, and :func:`run_checks`.

:func:`register_check` appends a check (the dynamics, eqs 11-13, is meant to be added that way
from :mod:`puu_pin.paper.dynamics`).
"""

from __future__ import annotations

from collections.abc import Iterable

from puu_pin.design import Design
from puu_pin.paper.check_types import Check, CheckResult, Context, Grid, make_grid
from puu_pin.paper.kinematic_checks import (
    check_fk_assumed,
    check_fk_general,
    check_ik,
    check_table1_radius,
    check_tool_ik,
    check_velocity,
)

CHECKS: list[Check] = [
    Check(
        "ik",
        "1-3",
        check_ik,
        "actuator displacements d_i for (alpha, beta, z): printed eqs 1-3 and "
        "their reading vs exact IK with parasitic motion [mm]",
    ),
    Check(
        "tool_ik",
        "4-6",
        check_tool_ik,
        "d_i for the drill direction (alpha, beta) and tool-tip height Z vs exact tool IK [mm]",
    ),
    Check(
        "fk_assumed",
        "7-9",
        check_fk_assumed,
        "each FK equation at poses meeting its own assumption "
        "(eq 7: beta = 0, z = z0; eq 8: alpha = 0, z = z0; eq 9: alpha = beta = 0) [deg, mm]",
    ),
    Check("fk_general", "7-9", check_fk_general, "eqs 9, 7, 8 chained as an FK on the whole grid [deg, mm]"),
    Check(
        "velocity",
        "10",
        check_velocity,
        "A, B, J = A^-1 B vs exact; relative Frobenius norms, angle "
        "columns of B and J divided by r; det relative [1]",
    ),
    Check(
        "table1_radius", "Table 1", check_table1_radius, "effect of Table 1's r = 75 mm on the exact IK [mm]"
    ),
]
"""The checks of the report, in order; :func:`register_check` appends."""


def register_check(check: Check) -> None:
    """Append a check to :data:`CHECKS` (e.g. the dynamics, eqs 11-13); names must be unique.

    Raises:
        ValueError: If a check of that name is already registered.
    """
    if any(c.name == check.name for c in CHECKS):
        raise ValueError(f"a paper check named {check.name!r} is already registered")
    CHECKS.append(check)


def run_checks(
    design: Design | None = None,
    grid: Grid | None = None,
    checks: Iterable[Check] | None = None,
    check_limits: bool = True,
) -> list[CheckResult]:
    """Run the checks (default all of :data:`CHECKS`) on a grid (default :func:`make_grid`).

    Args:
        design: The design; default the paper's (``Design()``).
        grid: The poses; default :func:`make_grid` of the design.
        checks: Which checks; default :data:`CHECKS`.
        check_limits: Keep only the poses the design reaches within its stroke and U-joint
            limits (default); False keeps every pose the legs can close.
    """
    design = Design() if design is None else design
    ctx = Context(design, make_grid(design) if grid is None else grid, check_limits)
    results: list[CheckResult] = []
    for check in CHECKS if checks is None else checks:
        results.extend(check.run(ctx))
    return results
