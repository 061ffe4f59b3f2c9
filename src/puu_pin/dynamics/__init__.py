"""dynamics layer of puu_pin."""
