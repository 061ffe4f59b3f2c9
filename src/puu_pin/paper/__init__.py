"""paper layer of puu_pin."""
