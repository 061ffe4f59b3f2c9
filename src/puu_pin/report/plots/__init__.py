"""Every figure of puu_pin, one module per subject; the layers below return data only.

Each function takes data and returns a matplotlib Figure built on its own Agg canvas
(:func:`puu_pin.report.plots.canvas.new_figure`, no pyplot state), or saves one to a path.
The subjects are imported by module path, so a command loads only the one it draws; this
``__init__`` re-exports nothing.
"""
