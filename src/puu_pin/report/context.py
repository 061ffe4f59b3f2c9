"""The study context: what every section of the study gets, and where it records what it shows."""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from puu_pin.output_files import make_folder
from puu_pin.report.figure_worker import fitted_bbox
from puu_pin.report.figure_writer import DeferredWriter, FigureWriter, save_figure
from puu_pin.report.html import Section, image_html, table_html
from puu_pin.robot import Robot

if TYPE_CHECKING:  # matplotlib is imported where a figure is built (the figure process, or a fallback)
    from matplotlib.figure import Figure

_PLACEHOLDER = "<!--puu-pin figure {}-->"
_PLACEHOLDER_PATTERN = re.compile(r"<!--puu-pin figure (\d+)-->")

DeferredFigures = dict[int, tuple[bytes | None, Path, str | Path | None, str]]
"""A section's figures built in another process: by number, the pickled request (None: the file
is written), the file, its output folder and its caption (:meth:`StudyContext.deferred_figures`)."""


def json_value(value: object) -> object:
    """A table cell as a JSON value: numbers stay numbers, non-finite floats and the rest text."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else str(float(value))
    return str(value)


@dataclass
class StudyContext:
    """What every section builder gets, and where it records what it shows.

    Attributes:
        robot: The robot of the design under study.
        out: Output directory (created and checked writable).
        quick: Smaller grids and trajectories (for tests and previews).
        results: Headline numbers for the summary, by key (SI, unit in the key).
        sections: Per section: every table's columns and rows, and every figure's file and
            caption (the ``sections`` part of ``results.json``).
        cache: Objects a later section reuses (the drilling plan for the 3D scene).
        section: Key of the section being built.
        kept_figures: When a dict, :meth:`figure` and :meth:`plot` also keep each matplotlib
            figure there by name, so a test can read the plotted data (:meth:`plot` then builds
            every figure in this process).
        scan: The registered CT scan of ``puu-pin study --ct`` (:class:`puu_pin.imaging.RegisteredScan`),
            or None: then the bone is the procedural one.
        writer: When set, :meth:`plot` and :meth:`figure` hand the PNG to it (a worker process
            may build and write it while the study goes on) and return a placeholder that
            :meth:`embedded` replaces by the embedded PNG once the file is written; else the
            PNG is written and embedded at once.
    """

    robot: Robot
    out: Path
    quick: bool = False
    results: dict[str, float] = field(default_factory=dict)
    sections: dict[str, dict] = field(default_factory=dict)
    cache: dict[str, object] = field(default_factory=dict)
    section: str = ""
    kept_figures: dict[str, Figure] | None = None
    writer: FigureWriter | DeferredWriter | None = None
    scan: object | None = None
    _placed: dict[int, tuple[Path, str]] = field(default_factory=dict, repr=False)

    def record(self) -> dict:
        """The ``results.json`` record of the section being built (created empty on first use)."""
        return self.sections.setdefault(self.section, {"tables": {}, "figures": []})

    def table(
        self, key: str, header: list[str], rows: list[list[object]], number_format: str = "{:.6g}"
    ) -> str:
        """An HTML table whose values also go into ``results.json`` under this section and key."""
        self.record()["tables"][key] = {
            "columns": list(header),
            "rows": [[json_value(v) for v in r] for r in rows],
        }
        return table_html(header, rows, number_format)

    def plot(
        self,
        function: Callable[..., Figure],
        name: str,
        caption: str,
        *args: Any,
        dpi: int = 110,
        **kwargs: Any,
    ) -> str:
        """Save the figure ``function(*args, **kwargs)`` builds as ``figures/NAME.png``, embed and record it.

        The way a section draws: the function (a plot of :mod:`puu_pin.report.plots`) and its data
        (numpy arrays and plain values) go to the :attr:`writer`, whose figure process builds and
        draws the figure, so this process neither builds it nor imports matplotlib. Without a
        worker (or for what the worker cannot do) the figure is built and drawn here, into the
        same bytes; the file is cropped as :meth:`figure` crops it
        (:func:`~puu_pin.report.figure_worker.fitted_bbox`).
        """
        if self.writer is None or self.kept_figures is not None:
            return self.figure(function(*args, **kwargs), name, caption, dpi)
        path = self._figure_path(name)
        index = self.writer.submit_plot(function, args, kwargs, path, dpi, root=self.out)
        return self._placeholder(index, path, caption)

    def figure(self, fig: Figure, name: str, caption: str, dpi: int = 110) -> str:
        """Save a figure already built as ``figures/NAME.png``, embed and record it.

        For a figure built by the caller (a notebook, a section that draws on a figure of its
        own); sections use :meth:`plot`. The figure (built on its own canvas,
        :func:`puu_pin.report.plots.canvas.new_figure`) is released after saving unless
        :attr:`kept_figures` keeps it. It is cropped by
        :func:`~puu_pin.report.figure_worker.fitted_bbox`: to its artists
        (``bbox_inches="tight"``) unless it has a constrained layout.
        """
        path = self._figure_path(name)
        bbox_inches = fitted_bbox(fig)
        if self.kept_figures is not None:
            self.kept_figures[name] = fig
        if self.writer is None:
            save_figure(fig, path, dpi, bbox_inches, root=self.out)
            return self.png(path, caption)
        index = self.writer.submit(fig, path, dpi, bbox_inches, root=self.out)
        return self._placeholder(index, path, caption)

    def _figure_path(self, name: str) -> Path:
        path = self.out / "figures" / f"{name}.png"
        make_folder(path.parent, root=self.out)
        return path

    def _placeholder(self, index: int, path: Path, caption: str) -> str:
        self.record()["figures"].append({"file": str(path.relative_to(self.out)), "caption": caption})
        self._placed[index] = (path, caption)
        return _PLACEHOLDER.format(index)

    def defer_figures(self) -> None:
        """From now on keep every figure's request for another process's writer (the lane's process).

        The figures of each section are then taken with :meth:`deferred_figures` and handed to
        the study's writer by :meth:`adopt`.
        """
        self.writer = DeferredWriter()
        self._placed = {}

    def deferred_figures(self) -> DeferredFigures:
        """The figures kept since the last call (:meth:`defer_figures`), by number, with their captions."""
        assert isinstance(self.writer, DeferredWriter)
        taken = {i: (*r, self._placed.pop(i)[1]) for i, r in self.writer.requests.items()}
        self.writer.requests = {}
        return taken

    def adopt(self, section: Section, figures: DeferredFigures) -> Section:
        """``section``, built in another process, with its figures (:meth:`deferred_figures`) written here.

        They go to :attr:`writer` (its figure process) under this context's numbers, and the
        section's placeholders are renumbered: the report embeds them as it embeds this
        process's own (:meth:`embedded`). Without a :class:`FigureWriter` they are drawn and
        embedded at once.
        """
        parts = {}
        for index, (request, path, root, caption) in figures.items():
            if isinstance(self.writer, FigureWriter):
                number = self.writer.submit_pickled(request, path, root)
                self._placed[number] = (Path(path), caption)
                parts[index] = _PLACEHOLDER.format(number)
            else:
                FigureWriter(use_worker=False).submit_pickled(request, path, root)
                parts[index] = image_html(Path(path).read_bytes(), caption)
        return replace(section, body=_PLACEHOLDER_PATTERN.sub(lambda m: parts[int(m.group(1))], section.body))

    def png(self, path: Path, caption: str) -> str:
        """Embed a PNG file written by a section, and record it."""
        self.record()["figures"].append({"file": str(Path(path).relative_to(self.out)), "caption": caption})
        return image_html(Path(path).read_bytes(), caption)

    def embedded(self, sections: list[Section], wait: bool) -> list[Section]:
        """``sections`` with the figures of :meth:`plot` and :meth:`figure` embedded.

        Args:
            sections: The sections built so far.
            wait: Wait for every figure's file (the final and the interrupted report); else a
                figure still being written shows as a one-line note (the report written
                between sections).
        """

        def embed(match: re.Match) -> str:
            index = int(match.group(1))
            path, caption = self._placed[index]
            assert self.writer is not None  # placeholders come from the writer only
            if wait:
                self.writer.finish(index)
            elif not self.writer.written(index):
                return "<p><em>(figure being written)</em></p>"
            return image_html(path.read_bytes(), caption)

        return [replace(s, body=_PLACEHOLDER_PATTERN.sub(embed, s.body)) for s in sections]


__all__ = ["DeferredFigures", "StudyContext", "json_value"]
