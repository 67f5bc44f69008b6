"""Shared look of the report figures: readable in print (styles and markers as well as colours)."""

from __future__ import annotations

import colorsys
import hashlib
import re
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.axis import Axis
from matplotlib.colors import to_hex, to_rgb
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, Locator, LogLocator, MaxNLocator, NullLocator

# Okabe-Ito: distinguishable for colour-blind readers and in greyscale together with the styles.
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
HATCHES = ("", "//", "..", "xx", "\\\\", "++", "oo", "--")
# Paul Tol's muted scheme: the colours after the first eight.
EXTRA_COLOURS = ("#882255", "#44AA99", "#999933", "#AA4499", "#661100", "#6699CC", "#888888")
EXTRA_MARKERS = ("h", "p", "8", "<", ">", "d", "H")
PALETTE = COLOURS + EXTRA_COLOURS
PALETTE_MARKERS = MARKERS + EXTRA_MARKERS
LINESTYLES = ("-", "--", "-.", ":")
FILLSTYLES = ("full", "none", "left", "top")
# Slots kept for a planner's declared standing (`Planner.standing`, stored with the run), so the
# candidate and its reference keep one look in every report; every other name gets a slot by a
# stable hash of its name among the first palette's others, the next free one on a clash.
STANDING_SLOTS = {"candidate": 0, "reference": 1}
HASHED = range(len(STANDING_SLOTS), len(COLOURS))


def _hash(text: str) -> int:
    return int.from_bytes(hashlib.sha256(text.encode("utf-8")).digest()[:4], "big")


def _free(preferred: int, taken: set[int]) -> int:
    """The preferred slot, else the next free one (every slot taken: the preferred one)."""
    for step in range(len(PALETTE)):
        slot = (preferred + step) % len(PALETTE)
        if slot not in taken:
            return slot
    return preferred % len(PALETTE)


def colour_slots(
    labels: Sequence[str], names: Mapping[str, str], standing: Mapping[str, str]
) -> dict[str, int]:
    """Planner name -> a PALETTE slot (its hue), distinct for every name while there are slots.

    A name takes its first label's standing's slot (in `labels` order), else a stable hash of
    the name into HASHED; names are placed in sorted order, so the same names always get the
    same slots whatever else the store holds. Every label of a name shares its hue (`shades`)."""
    first: dict[str, str] = {}
    for label in labels:
        first.setdefault(names[label], label)
    slots: dict[str, int] = {}
    taken: set[int] = set()
    by_standing = sorted(first, key=lambda n: (standing.get(first[n], "") not in STANDING_SLOTS, n))
    for name in by_standing:
        kept = STANDING_SLOTS.get(standing.get(first[name], ""))
        if kept is not None and kept in taken:
            kept = None
        preferred = kept if kept is not None else HASHED[_hash(name) % len(HASHED)]
        slot = _free(preferred, taken)
        slots[name] = slot
        taken.add(slot)
    return slots


# how far a planner's last label's shade is mixed with white (a dark hue) or black (a light one),
# and at most how far two neighbouring labels' shades are apart
MOST_TINT, MOST_SHADE, SHADE_STEP = 0.65, 0.55, 0.3


def shades(colour: str, count: int) -> list[str]:
    """`count` shades of one hue for the labels of one planner: the planner's colour first, then
    ones mixed with more and more white (with black for a light colour such as yellow), evenly
    spaced, so that a sweep reads as one planner and its order as a ramp."""
    if count <= 1:
        return [colour][:count]
    rgb = to_rgb(colour)
    light = colorsys.rgb_to_hls(*rgb)[1] >= 0.55
    step = min(SHADE_STEP, (MOST_SHADE if light else MOST_TINT) / (count - 1))
    out = [colour]
    for rank in range(1, count):
        t = step * rank
        mixed = tuple(c * (1 - t) if light else c + (1 - c) * t for c in rgb)
        out.append(to_hex(mixed))
    return out


class Styles:
    """A fixed look per planner label, the same in every figure and in every report.

    Every planner name gets its own hue and marker while the palette lasts (`colour_slots`: a
    name keeps its slot across reports); its labels (a sweep) are shades of that hue in the
    order given (`shades`: the planner's colour first), and their line style, the marker's fill
    and the hatch count them too (the first label solid, filled, unhatched), so that they stay
    apart in greyscale.
    `names` maps label -> planner name (a label missing from it is its own name); `standing`
    maps label -> its planner's declared standing (`antbench.report.roles`).
    """

    def __init__(
        self,
        labels: Sequence[str],
        names: Mapping[str, str] | None = None,
        standing: Mapping[str, str] | None = None,
    ) -> None:
        names = dict(names or {})
        name_of = {label: names.get(label, label) for label in labels}
        slots = colour_slots(list(labels), name_of, dict(standing or {}))
        members: dict[str, list[str]] = {}
        for label in labels:
            members.setdefault(name_of[label], []).append(label)
        hues = {name: shades(PALETTE[slots[name]], len(group)) for name, group in members.items()}
        self._by_label: dict[str, dict[str, str]] = {}
        for label in labels:
            name = name_of[label]
            rank = members[name].index(label)
            self._by_label[label] = {
                "color": hues[name][rank],
                "linestyle": LINESTYLES[rank % len(LINESTYLES)],
                "marker": PALETTE_MARKERS[slots[name]],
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


class SpanLogLocator(Locator):
    """Ticks of a log axis that always label its span: decades over two decades or more, 1-2-5
    within one to two, and evenly spaced values within less than one (decade ticks alone left an
    axis whose values all lie within a decade, 5-25 ms say, with no number on it)."""

    def __call__(self) -> Sequence[float]:
        low, high = self.axis.get_view_interval()
        return self.tick_values(low, high)

    def tick_values(self, vmin: float, vmax: float) -> Sequence[float]:
        low, high = sorted((vmin, vmax))
        if not (low > 0 and np.isfinite(high)) or high / low >= 100:
            return LogLocator(base=10).tick_values(vmin, vmax)
        if high / low >= 10:
            return LogLocator(base=10, subs=(1.0, 2.0, 5.0)).tick_values(vmin, vmax)
        ticks = MaxNLocator(nbins=4, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)
        return [t for t in ticks if t > 0]


def log_ticks(axis: Axis) -> None:
    """Ticks on a log axis that label its span (`SpanLogLocator`) as plain numbers (0.01, 1,
    100) and no minor ticks: matplotlib's default labels are mathtext (10 to a power), whose
    parsing and the minor ticks' layout were most of the cost of drawing a log axis."""
    axis.set_major_locator(SpanLogLocator())
    axis.set_minor_locator(NullLocator())
    axis.set_major_formatter(FuncFormatter(_plain))


TICK_WIDTH = 18  # characters per line of a label under an axis
TICK_LINES = 3  # lines of it; a longer label ends in an ellipsis (the legend and tables hold it)


def tick_text(label: str, width: int = TICK_WIDTH, lines: int = TICK_LINES) -> str:
    """A label as a tick shows it: wrapped at `width` characters, at most `lines` lines. A long
    label written on one line (a suite's label can be any text) pushed the axes out of the
    figure until matplotlib's layout gave up and drew it collapsed."""
    wrapped = textwrap.wrap(label, width, break_on_hyphens=True) or [label]
    if len(wrapped) > lines:
        wrapped = wrapped[:lines]
        wrapped[-1] = wrapped[-1][: width - 1] + "…"
    return "\n".join(wrapped)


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
# zlib level of the PNG files: 3 instead of Pillow's 6 made encoding a third cheaper (it was a
# sixth of drawing the default report's figures) for files about a tenth larger
PNG_COMPRESSION = 3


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
            extra = {"pil_kwargs": {"compress_level": PNG_COMPRESSION}} if fmt == "png" else {}
            figure.savefig(path, format=fmt, dpi=150, metadata=_metadata(fmt), **extra)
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


def slug(text: str) -> str:
    """A file-name-safe stem for a map or family name (readable; two names may share one: for a
    figure's file, `figure_stem`)."""
    out = "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in text)
    return "-".join(part for part in out.split("-") if part) or "x"


_HASHED = re.compile(r"-[0-9a-f]{16}$")


def figure_stem(text: str) -> str:
    """A figure's file stem for a map, family or label name, one per name: a name that is a safe
    stem already (ASCII letters, digits, '-' and '_', no capitals: a case-insensitive file system
    must not merge two of them) is its own stem; any other gets a hash of the name appended
    (`w/1` and `w-1` are `w-1-<hash>` and `w-1`), and so does a safe name that ends as a hashed
    stem does, so no name can take another's figure file."""
    out = "".join(ch if ch.isascii() and (ch.isalnum() or ch in "-_") else "-" for ch in text)
    stem = "-".join(part for part in out.split("-") if part) or "x"
    if stem == text and text == text.lower() and not _HASHED.search(text):
        return stem
    return f"{stem}-{hashlib.sha1(text.encode()).hexdigest()[:16]}"
