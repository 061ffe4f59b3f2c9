"""The design-studies layer.

Sweeps and optimization over the design parameters, on Dask. Imports analysis, paper and below;
figures of a sweep are drawn in :mod:`puu_pin.report.plots`.
"""

from puu_pin.studies.optimizer import PENALTY, Objective, OptimizeResult, optimize, pareto_front
from puu_pin.studies.sweep import (
    CRITERIA,
    DEFAULT_CHUNK_SIZE,
    WORKSPACE_CRITERIA,
    Case,
    Criterion,
    Options,
    SweepTable,
    axis_values,
    check_bounds,
    check_criteria,
    check_execution,
    connect,
    evaluate_designs,
    grid,
    latin_hypercube,
    load_table,
    machine_workers,
    random_designs,
    run_sweep,
    spec_hash,
    write_csv,
)

__all__ = [
    "CRITERIA",
    "DEFAULT_CHUNK_SIZE",
    "PENALTY",
    "WORKSPACE_CRITERIA",
    "Case",
    "Criterion",
    "Objective",
    "OptimizeResult",
    "Options",
    "SweepTable",
    "axis_values",
    "check_bounds",
    "check_criteria",
    "check_execution",
    "connect",
    "evaluate_designs",
    "grid",
    "latin_hypercube",
    "load_table",
    "machine_workers",
    "optimize",
    "pareto_front",
    "random_designs",
    "run_sweep",
    "spec_hash",
    "write_csv",
]
