"""The report layer: the study of one design as data files and one HTML page, and every figure.

Its modules are entry points, imported by module path (the CLI loads only the one it runs: a
plot of :mod:`puu_pin.report.plots` without the whole study), so this ``__init__`` re-exports
nothing:

- :mod:`puu_pin.report.study`: the runner (``run_study``, the ``SECTIONS`` in report order).
- :mod:`puu_pin.report.context`: the :class:`~puu_pin.report.context.StudyContext` every section gets.
- :mod:`puu_pin.report.sections`: one module per section.
- :mod:`puu_pin.report.plots`: one module per figure subject (data in, matplotlib Figure out).
- :mod:`puu_pin.report.html`: the page and its tables, figures and embedded scene.

The top layer below the CLI: it imports every other layer, none imports it.
"""
