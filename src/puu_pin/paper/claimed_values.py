"""What the paper states: its Section 7 and Conclusions numbers, and the designs of its studies.

Fernandes & Selvakumar (2018). The claim rows (:mod:`puu_pin.paper.claim_rows`) set the model's
values beside these; nothing here is computed.
"""

PAPER = {
    "alpha_range_deg": (-40.0, 60.0),
    "beta_range_deg": (-75.0, 120.0),
    "max_tilt_x_deg": 45.0,
    "max_tilt_y_deg": 52.0,
    "leg_50_100_tilt_x_pct": -9.7,
    "leg_50_100_tilt_y_pct": -99.7,
    "theta0_tilt_x_trend": "decreases as theta0 grows",
    "theta0_tilt_y_trend": "increases as theta0 grows",
}
"""The paper's numbers (Section 7 and Conclusions), and its statements on the initial angle."""

LEG_STUDY_M = (0.05, 0.10)
"""The leg lengths L [m] of the paper's leg-length study (50 -> 100 mm)."""

THETA0_STUDY_DEG = (60.0, 65.0, 70.0, 75.0, 80.0)
"""The initial angles theta0 [deg] of the paper's initial-angle study (Fig. 5)."""
