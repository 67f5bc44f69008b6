"""Shared look of the report figures: readable in print (styles and markers as well as colours)."""

from __future__ import annotations

from collections.abc import Sequence
from itertools import cycle
from pathlib import Path

from matplotlib import rc_context
from matplotlib.figure import Figure

# Okabe-Ito: distinguishable for colour-blind readers and in greyscale together with the styles.
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442")
LINESTYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
HATCHES = ("", "//", "..", "xx", "\\\\", "++", "oo", "--")


class Styles:
    """A fixed colour, line style, marker and hatch per planner label, the same in every figure."""

    def __init__(self, labels: Sequence[str]) -> None:
        colours, lines, marks, hatches = (
            cycle(COLOURS),
            cycle(LINESTYLES),
            cycle(MARKERS),
            cycle(HATCHES),
        )
        self._by_label = {
            label: {
                "color": next(colours),
                "linestyle": next(lines),
                "marker": next(marks),
                "hatch": next(hatches),
            }
            for label in labels
        }

    def line(self, label: str) -> dict[str, str]:
        s = self._by_label[label]
        return {"color": s["color"], "linestyle": s["linestyle"]}

    def colour(self, label: str) -> str:
        return self._by_label[label]["color"]

    def marker(self, label: str) -> str:
        return self._by_label[label]["marker"]

    def hatch(self, label: str) -> str:
        return self._by_label[label]["hatch"]


def new_figure(width: float = 7.0, height: float = 4.0) -> Figure:
    figure = Figure(figsize=(width, height), layout="constrained")
    return figure


def save(
    figure: Figure, folder: Path, stem: str, formats: Sequence[str] = ("png", "svg")
) -> list[Path]:
    """Write the figure once per format (PNG at 150 dpi for screens and Markdown, SVG for print)."""
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for fmt in formats:
        path = folder / f"{stem}.{fmt}"
        # a fixed salt for the SVG's element ids: the same store gives byte-identical files
        with rc_context({"svg.hashsalt": stem}):
            figure.savefig(path, format=fmt, dpi=150, metadata=_metadata(fmt))
        out.append(path)
    return out


def _metadata(fmt: str) -> dict[str, str | None]:
    """Leave out the creation date so that the same store gives the same files."""
    if fmt == "svg":
        return {"Date": None}
    if fmt == "pdf":
        return {"CreationDate": None}
    return {}


def slug(text: str) -> str:
    """A file-name-safe stem for a map or family name."""
    out = "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in text)
    return "-".join(part for part in out.split("-") if part) or "x"
