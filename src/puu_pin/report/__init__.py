"""report layer of puu_pin."""
