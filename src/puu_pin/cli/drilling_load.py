"""The drilling-load options of ``puu-pin dynamics`` and ``puu-pin accuracy``: one parser, one rule.

Two exclusive ways to give the load:

- the process model (the default): ``--bone`` (default :data:`puu_pin.process.DEFAULT_BONE`) and
  ``--rpm`` (default :data:`puu_pin.process.DEFAULT_SPEED_RPM`), at the command's feed and the
  design's bit (:meth:`puu_pin.dynamics.DrillingLoad.default`);
- a constant: ``--constant-load`` (the former assumption, 30 N / 0.03 N m,
  :meth:`puu_pin.dynamics.DrillingLoad.constant`) or ``--thrust-n`` / ``--torque-nm`` (a value
  not given is the former constant's).

Mixing the two is refused with one line naming the options (exit 2).
"""

from __future__ import annotations

import argparse

from puu_pin.design import Design
from puu_pin.process import DEFAULT_BONE, DEFAULT_SPEED_RPM

# load_from_args imports puu_pin.dynamics inside: pinocchio's dynamics are not for `puu-pin --help`.


def add_load_options(parser: argparse.ArgumentParser, torque: bool = True) -> None:
    """``--bone``, ``--rpm``, ``--constant-load``, ``--thrust-n`` and (``torque``) ``--torque-nm``."""
    parser.add_argument(
        "--bone",
        default=None,
        help="the process model's bone for the load (human_cortical, bovine_cortical, synthetic_femur, "
        f"cancellous) [{DEFAULT_BONE}]",
    )
    parser.add_argument(
        "--rpm",
        type=float,
        default=None,
        help=f"spindle speed of the process model [rpm] ({DEFAULT_SPEED_RPM:g})",
    )
    parser.add_argument(
        "--constant-load",
        action="store_true",
        help="the former constant load, 30 N thrust and 0.03 N m torque (an order-of-magnitude assumption)",
    )
    parser.add_argument(
        "--thrust-n", type=float, default=None, help="a constant thrust [N] instead of the process model"
    )
    if torque:
        parser.add_argument(
            "--torque-nm",
            type=float,
            default=None,
            help="a constant drilling torque [N m] instead of the process model",
        )


def load_from_args(args: argparse.Namespace, design: Design, feed_rate: float):
    """The :class:`~puu_pin.dynamics.DrillingLoad` the options ask for, at ``feed_rate`` [m/s].

    None when no load option is given: the library's default load
    (:meth:`~puu_pin.dynamics.DrillingLoad.default`), which ``feed_dynamics`` builds once it has
    checked the feed (so a bad ``--feed-mm-s`` is reported as the feed's error).

    Raises:
        ValueError: Process options mixed with constant ones (one line naming them); a thrust or
            torque out of range.
        InvalidValueError: A bone, speed or feed outside the process model's ranges.
    """
    from puu_pin.dynamics import CONSTANT_THRUST, CONSTANT_TORQUE, DrillingLoad

    torque = getattr(args, "torque_nm", None)
    process = [name for name, value in (("--bone", args.bone), ("--rpm", args.rpm)) if value is not None]
    constant = [
        name
        for name, given in (
            ("--constant-load", args.constant_load),
            ("--thrust-n", args.thrust_n is not None),
            ("--torque-nm", torque is not None),
        )
        if given
    ]
    if process and constant:
        verb = "sets" if len(process) == 1 else "set"
        raise ValueError(
            f"{' and '.join(process)} {verb} the process model's load, {' and '.join(constant)} a "
            "constant one: give one or the other"
        )
    if constant:
        return DrillingLoad(
            thrust=CONSTANT_THRUST if args.thrust_n is None else args.thrust_n,
            torque=CONSTANT_TORQUE if torque is None else torque,
        )
    if not process:
        return None
    return DrillingLoad.default(
        design,
        feed_rate,
        bone=DEFAULT_BONE if args.bone is None else args.bone,
        speed_rpm=DEFAULT_SPEED_RPM if args.rpm is None else args.rpm,
    )
