"""analysis layer of puu_pin."""
