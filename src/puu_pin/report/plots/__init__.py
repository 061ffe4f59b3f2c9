"""Every figure of puu_pin, one module per subject; the layers below return data only."""
