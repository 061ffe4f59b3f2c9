"""cli layer of puu_pin."""
