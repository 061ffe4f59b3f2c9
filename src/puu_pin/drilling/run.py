"""The record of one simulated drilling run (:class:`DrillingRun`), its CSV and JSON."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from puu_pin.drilling.heat import HeatFigures
from puu_pin.output_files import open_output, write_text


@dataclass
class DrillingRun:
    """A drilling run on the robot, SI, robot (base) frame.

    Attributes:
        t: (N,) times [s].
        depth: (N,) tip depth past the entry along the hole, compliance included [m].
        thrust, torque: (N,) process thrust [N] and torque [N m] on the bit.
        thrust_measured: (N,) the force sensor's thrust (with noise) the detector saw [N].
        tip: (N, 3) tip positions [m] (rigid robot plus compliance times the wrench).
        tip_rigid: (N, 3) tip positions of the rigid robot [m].
        actuator_forces: (N, 3) [N]; d: (N, 3) actuator displacements [m].
        feed_command: (N,) commanded feed speed [m/s].
        depth_command: (N,) commanded tip depth [m].
        breakthrough_time: When the tip left the far cortex [s] (None: it did not).
        detected_time: When the detector raised its alarm [s] (None: it did not).
        stop_time: When the stop command took effect (detection + latency) [s] (None: never).
        overdrill: How far the tip went past the far surface [m] (0 if it never reached it).
        far_exit: Depth of the far surface [m].
        recoil: Tip travel from the compliance alone at the breakthrough [m] (C times the lost
            wrench, along the hole).
        heat: The heat figures (None when not computed).
        options: The run's parameters (JSON-able, SI).
    """

    t: np.ndarray
    depth: np.ndarray
    thrust: np.ndarray
    torque: np.ndarray
    thrust_measured: np.ndarray
    tip: np.ndarray
    tip_rigid: np.ndarray
    actuator_forces: np.ndarray
    d: np.ndarray
    feed_command: np.ndarray
    depth_command: np.ndarray
    breakthrough_time: float | None
    detected_time: float | None
    stop_time: float | None
    overdrill: float
    far_exit: float
    recoil: float
    heat: HeatFigures | None = None
    options: dict = field(default_factory=dict)

    @property
    def temperature_max_c(self) -> float | None:
        """Highest hole-wall temperature [degC]."""
        return None if self.heat is None else self.heat.temperature_max_c

    @property
    def necrosis_radius(self) -> float | None:
        """Largest distance from the axis where the dose reached the threshold [m]."""
        return None if self.heat is None else self.heat.necrosis_radius

    @property
    def heat_in(self) -> float | None:
        """Heat put into the bone [J]."""
        return None if self.heat is None else self.heat.heat_in

    @property
    def heat_stored(self) -> float | None:
        """Heat held by the bone at the end [J]."""
        return None if self.heat is None else self.heat.heat_stored

    @property
    def heat_lost(self) -> float | None:
        """Heat conducted out through the model's boundary [J]."""
        return None if self.heat is None else self.heat.heat_lost

    def summary(self) -> dict:
        """JSON-able summary, SI with units in the keys."""
        out = {
            "breakthrough_time_s": self.breakthrough_time,
            "detected_time_s": self.detected_time,
            "stop_time_s": self.stop_time,
            "overdrill_m": self.overdrill,
            "recoil_m": self.recoil,
            "far_exit_m": self.far_exit,
            "peak_thrust_N": float(self.thrust.max()),
            "peak_torque_Nm": float(self.torque.max()),
            "peak_actuator_force_N": float(np.abs(self.actuator_forces).max()),
            "duration_s": float(self.t[-1]),
        }
        if self.heat is not None:
            out |= {
                "temperature_max_c": self.heat.temperature_max_c,
                "necrosis_radius_m": self.heat.necrosis_radius,
                "cem43_wall_min": self.heat.cem43_wall,
                "heat_in_J": self.heat.heat_in,
                "heat_stored_J": self.heat.heat_stored,
                "heat_lost_J": self.heat.heat_lost,
            }
        out["options"] = self.options
        return out

    def summary_line(self) -> str:
        """One line for a terminal (mm, s, N, degC)."""
        det = "no detection" if self.detected_time is None else f"detected at {self.detected_time:.3f} s"
        line = (
            f"drill: peak thrust {self.thrust.max():.1f} N, torque {self.torque.max() * 1e3:.1f} N mm, "
            f"breakthrough {_fmt(self.breakthrough_time)} s, {det}, overdrill {self.overdrill * 1e3:.3f} mm"
        )
        if self.heat is not None:
            line += (
                f", wall {self.heat.temperature_max_c:.1f} degC, necrosis radius "
                f"{self.heat.necrosis_radius * 1e3:.2f} mm"
            )
        return line


def _fmt(value: float | None) -> str:
    return "none" if value is None else f"{value:.3f}"


_COLUMNS = (
    ["t_s", "depth_m", "thrust_N", "thrust_measured_N", "torque_Nm", "feed_command_m_s"]
    + [f"tip_{a}_m" for a in "xyz"]
    + [f"f{i}_N" for i in (1, 2, 3)]
    + [f"d{i}_m" for i in (1, 2, 3)]
)
"""The columns of ``drill.csv``."""

_ROW = ",".join(["%.6f"] + ["%.9e"] * (len(_COLUMNS) - 1)) + "\r\n"  # csv.writer's line end


def write_run(run: DrillingRun, folder: str | Path) -> tuple[Path, Path]:
    """``drill.csv`` (one row per sample, SI units in the column names) and ``drill.json``.

    The rows are formatted in one pass over Python floats (``%.6f`` for the time, ``%.9e`` for the
    rest, csv's CRLF line end): the bytes of ``csv.writer`` writing each value formatted
    alone, which no number's text needs quoting for (tests/test_drilling_csv.py holds it to
    that route).
    """
    folder = Path(folder)
    csv_path, json_path = folder / "drill.csv", folder / "drill.json"
    scalars = (run.t, run.depth, run.thrust, run.thrust_measured, run.torque, run.feed_command)
    table = np.column_stack([*scalars, run.tip, run.actuator_forces, run.d])
    with open_output(csv_path, "w", root=folder, newline="") as handle:  # never through a link
        csv.writer(handle).writerow(_COLUMNS)
        handle.writelines(_ROW % tuple(row) for row in table.tolist())
    write_text(json_path, json.dumps(run.summary(), indent=2), root=folder)
    return csv_path, json_path
