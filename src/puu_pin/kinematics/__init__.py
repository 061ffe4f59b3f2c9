"""kinematics layer of puu_pin."""
