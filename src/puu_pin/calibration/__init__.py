"""The calibration layer: identify an as-built robot's deviations from measured tips.

:func:`identify` fits the deviations of :class:`~puu_pin.design.Deviations` to measured tip
positions (and axes) at known actuator readings and returns a :class:`CalibrationResult`, whose
``robot`` is the calibrated :class:`~puu_pin.Robot`; :func:`plan_calibration_poses` picks the
measurement poses; :func:`analyse` is the identifiability analysis (the SVD of the scaled
identification Jacobian). Sits above the robot (beside analysis, paper and interop): it returns
a Robot.
"""

from puu_pin.calibration.identifiability import Identifiability, analyse
from puu_pin.calibration.identification import CalibrationResult, identify
from puu_pin.calibration.poses import plan_calibration_poses

__all__ = ["CalibrationResult", "Identifiability", "analyse", "identify", "plan_calibration_poses"]
