"""studies layer of puu_pin."""
