"""Shared look of the report figures: readable in print (styles and markers as well as colours)."""

from __future__ import annotations

import hashlib
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

from matplotlib import rc_context
from matplotlib.axis import Axis
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, NullLocator

# Okabe-Ito: distinguishable for colour-blind readers and in greyscale together with the styles.
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
HATCHES = ("", "//", "..", "xx", "\\\\", "++", "oo", "--")
# Paul Tol's muted scheme, for planner names that PLANNER_LOOKS does not declare (plugins).
EXTRA_COLOURS = ("#882255", "#44AA99", "#999933", "#AA4499", "#661100", "#6699CC", "#888888")
EXTRA_MARKERS = ("h", "p", "8", "<", ">", "d", "H")
LINESTYLES = ("-", "--", "-.", ":")
FILLSTYLES = ("full", "none", "left", "top")

# The one place that gives a planner name its look: an index into COLOURS and MARKERS,
# so a planner keeps its colour in every report, whatever else the store holds. A name not listed
# here (a plugin's) gets a slot of EXTRA_COLOURS picked by a stable hash of its name.
PLANNER_LOOKS: dict[str, int] = {
    "aco-modified": 0,
    "aco-classic": 1,
    "rrtstar": 2,
    "informed-rrtstar": 3,
    "rrtconnect": 4,
    "prmstar": 5,
    "astar": 6,
    "bitstar": 7,
}


def _extra_slots(names: Sequence[str]) -> dict[str, int]:
    """Undeclared names -> distinct EXTRA_COLOURS slots: a stable hash, the next free slot on a
    clash (names in sorted order, so the same names always get the same slots)."""
    slots: dict[str, int] = {}
    for name in sorted(set(names)):
        digest = hashlib.sha256(name.encode("utf-8")).digest()
        slot = int.from_bytes(digest[:4], "big") % len(EXTRA_COLOURS)
        for step in range(len(EXTRA_COLOURS)):
            candidate = (slot + step) % len(EXTRA_COLOURS)
            if candidate not in slots.values():
                slot = candidate
                break
        slots[name] = slot
    return slots


class Styles:
    """A fixed look per planner label, the same in every figure and in every report.

    The colour and marker follow the label's planner *name* (PLANNER_LOOKS); the line style, the
    marker's fill and the hatch tell the labels of one name apart, in the order given (the first
    label solid, filled, unhatched).
    `names` maps label -> planner name; a label missing from it is its own name.
    """

    def __init__(self, labels: Sequence[str], names: Mapping[str, str] | None = None) -> None:
        names = dict(names or {})
        name_of = {label: names.get(label, label) for label in labels}
        extra = _extra_slots([n for n in name_of.values() if n not in PLANNER_LOOKS])
        seen: dict[str, int] = {}
        self._by_label: dict[str, dict[str, str]] = {}
        for label in labels:
            name = name_of[label]
            rank = seen.get(name, 0)
            seen[name] = rank + 1
            if name in PLANNER_LOOKS:
                colour, marker = COLOURS[PLANNER_LOOKS[name]], MARKERS[PLANNER_LOOKS[name]]
            else:
                colour, marker = EXTRA_COLOURS[extra[name]], EXTRA_MARKERS[extra[name]]
            self._by_label[label] = {
                "color": colour,
                "linestyle": LINESTYLES[rank % len(LINESTYLES)],
                "marker": marker,
                "fillstyle": FILLSTYLES[rank % len(FILLSTYLES)],
                "hatch": HATCHES[rank % len(HATCHES)],
            }

    def line(self, label: str) -> dict[str, str]:
        s = self._by_label[label]
        return {"color": s["color"], "linestyle": s["linestyle"]}

    def colour(self, label: str) -> str:
        return self._by_label[label]["color"]

    def marker(self, label: str) -> str:
        return self._by_label[label]["marker"]

    def points(self, label: str) -> dict[str, str]:
        """Marker, its fill and colour, for a label drawn as points (no line)."""
        s = self._by_label[label]
        return {"color": s["color"], "marker": s["marker"], "fillstyle": s["fillstyle"]}

    def hatch(self, label: str) -> str:
        return self._by_label[label]["hatch"]


def _plain(value: float, _position: object = None) -> str:
    return f"{value:g}"


def log_ticks(axis: Axis) -> None:
    """Decade ticks on a log axis labelled as plain numbers (0.01, 1, 100) and no minor ticks:
    matplotlib's default labels are mathtext (10 to a power), whose parsing and the minor
    ticks' layout were most of the cost of drawing a log axis."""
    axis.set_minor_locator(NullLocator())
    axis.set_major_formatter(FuncFormatter(_plain))


def new_figure(width: float = 7.0, height: float = 4.0) -> Figure:
    figure = Figure(figsize=(width, height), layout="constrained")
    return figure


def fixed_figure(
    width: float,
    height: float,
    *,
    left: float,
    right: float,
    bottom: float,
    top: float,
    gap: float,
    columns: int,
) -> Figure:
    """A figure whose margins and gap between `columns` axes are fixed in inches. For the many
    small figures of one kind (an anytime figure per problem): a layout engine makes savefig draw
    each figure twice, once to lay it out, which was about 40% of their cost."""
    figure = Figure(figsize=(width, height))
    axes_width = (width - left - right - gap * (columns - 1)) / columns
    figure.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        bottom=bottom / height,
        top=1 - top / height,
        wspace=gap / axes_width,
    )
    return figure


FORMATS = ("png", "svg", "pdf")


def save(
    figure: Figure, folder: Path, stem: str, formats: Sequence[str] = ("png", "svg")
) -> list[Path]:
    """Write the figure once per format (PNG at 150 dpi for screens and Markdown, SVG or PDF for
    print). The layout is computed once, for the first format, then frozen: a second format
    only renders the same layout again."""
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for fmt in formats:
        path = folder / f"{stem}.{fmt}"
        # a fixed salt for the SVG's element ids: the same store gives byte-identical files
        with rc_context({"svg.hashsalt": stem}):
            figure.savefig(path, format=fmt, dpi=150, metadata=_metadata(fmt))
        figure.set_layout_engine("none")
        out.append(path)
    return out


def _metadata(fmt: str) -> dict[str, str | None]:
    """Leave out the creation date so that the same store gives the same files."""
    if fmt == "svg":
        return {"Date": None}
    if fmt == "pdf":
        return {"CreationDate": None}
    return {}


_HASHED = re.compile(r"-[0-9a-f]{16}$")


def slug(text: str) -> str:
    """A file-name-safe stem for a map, family or label name, one per name: a name that is a safe
    stem already (ASCII letters, digits, '-' and '_', no capitals: a case-insensitive file system
    must not merge two of them) is its own stem; any other gets a hash of the name appended
    (`w/1` and `w-1` are `w-1-<hash>` and `w-1`), and so does a safe name that ends as a hashed
    stem does, so no name can take another's figure file."""
    out = "".join(ch if ch.isascii() and (ch.isalnum() or ch in "-_") else "-" for ch in text)
    stem = "-".join(part for part in out.split("-") if part) or "x"
    if stem == text and text == text.lower() and not _HASHED.search(text):
        return stem
    return f"{stem}-{hashlib.sha1(text.encode()).hexdigest()[:16]}"
