"""report.sections layer of puu_pin."""
