"""description layer of puu_pin."""
