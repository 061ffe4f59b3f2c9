"""collision layer of puu_pin."""
