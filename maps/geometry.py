"""Exact, compiled segment-against-grid tests: the one rule the harness and OMPL checks share.

Cell (r, c) is the closed square [r - 0.5, r + 0.5] x [c - 0.5, c + 0.5]. A segment is clear when

- without corner cutting: it meets no blocked cell at all, not even at a corner point, so a diagonal
  grid move needs both side cells free and no segment squeezes between two blocked cells that touch
  diagonally (the MovingAI rule, applied to any segment);
- with corner cutting: it meets the interior of no blocked cell and does not run along an edge
  shared by two blocked cells (a cell outside the map counts as blocked here): touching a blocked
  cell's edge or corner is allowed and so is passing through the point where two blocked cells
  touch diagonally, as in the MATLAB-style ACO papers, but a wall has no zero-width crack to slip
  through, not even along the map's border. In other words: the segment keeps out of the interior
  of the blocked region (the union of the closed blocked cells).

The test walks the columns the segment spans and, in each, the rows its clipped part spans: every
cell it touches is looked at once, nothing is sampled. Both endpoints must lie inside the map's
rectangle [-0.5, H - 0.5] x [-0.5, W - 0.5].

Every decision is exact for any float endpoints, not only on the half-cell lattice: which columns
and rows a segment reaches is decided by comparing coordinates with cell boundaries (half-integers,
exact in floats), and where the segment crosses a column boundary is compared with a row boundary
by the sign of a 2x2 determinant, computed in floats with a proven error bound and, when that bound
cannot decide (the segment passes within rounding of a cell corner, as every diagonal grid move
does), exactly: error-free sums and products (Dekker, Knuth) and the sign of their sum (Shewchuk's
expansion arithmetic). A product that could lose bits to underflow (a coordinate within about
1e-120 of zero but not zero) leaves the compiled test (`segment_verdict`) undecided; `segment_clear`
and the judge (`first_blocked_segment`) then decide with `exact_segment_clear`, the same walk in
rational arithmetic (`fractions.Fraction` of a float is exact), and compiled callers
(`segment_surely_clear`: the shortcut) count it as not clear.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from numba import njit

CLEAR, BLOCKED, UNDECIDED = 1, 0, -1
_SPLITTER = 134217729.0  # 2**27 + 1: Dekker's split of a float into two 26-bit halves
_TINY = 2.0**-900  # a product below this may have lost bits to underflow
_FILTER = 2.0**-50  # 8 units in the last place: bounds the rounding of a computed crossing
_FLOOR = 2.0**-900  # the absolute part of that bound (underflow in the crossing's products)


# -- error-free arithmetic ------------------------------------------------------------------------
@njit(cache=True, nogil=True)
def _two_sum(a: float, b: float) -> tuple[float, float]:
    """(s, e) with s = fl(a + b) and s + e = a + b exactly (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@njit(cache=True, nogil=True)
def _split(a: float) -> tuple[float, float]:
    c = _SPLITTER * a
    high = c - (c - a)
    return high, a - high


@njit(cache=True, nogil=True)
def _two_product(a: float, b: float) -> tuple[float, float, bool]:
    """(p, e, exact) with p = fl(a * b) and p + e = a * b exactly (Dekker) unless the product is
    so small that underflow may have lost bits (`exact` is then False)."""
    p = a * b
    if a != 0.0 and b != 0.0 and abs(p) < _TINY:
        return p, 0.0, False
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, al * bl - (((p - ah * bh) - al * bh) - ah * bl), True


@njit(cache=True, nogil=True)
def _sign_of_sum(terms: np.ndarray) -> int:
    """The sign of the exact sum of `terms` (Shewchuk's grow-expansion with zero elimination:
    the components stay nonoverlapping and increasing, so the largest one has the sum's sign)."""
    parts = np.empty(terms.shape[0])
    count = 0
    for x in terms:
        q = x
        kept = 0
        for i in range(count):
            q, e = _two_sum(q, parts[i])
            if e != 0.0:
                parts[kept] = e
                kept += 1
        if q != 0.0:
            parts[kept] = q
            kept += 1
        count = kept
    if count == 0:
        return 0
    return 1 if parts[count - 1] > 0.0 else -1


@njit(cache=True, nogil=True)
def _exact_side(y0: float, x0: float, y1: float, x1: float, xs: float, h: float) -> int:
    """The sign of Y(xs) - h, exactly, where Y is the line through (x0, y0) and (x1, y1), x0 < x1;
    2 when it cannot be told in floats (a product that may have underflowed).

    Y(xs) - h has the sign of q * r - p * s, with p = x0 - xs, q = y0 - h, r = x1 - xs,
    s = y1 - h (each difference exact as a two-term sum)."""
    p, pe = _two_sum(x0, -xs)
    q, qe = _two_sum(y0, -h)
    r, re = _two_sum(x1, -xs)
    s, se = _two_sum(y1, -h)
    if pe == 0.0 and qe == 0.0 and re == 0.0 and se == 0.0:  # lattice points: no tails
        a, ae, a_ok = _two_product(q, r)
        b, be, b_ok = _two_product(p, s)
        if a_ok and b_ok and ae == 0.0 and be == 0.0:
            return 1 if a > b else (-1 if a < b else 0)
    terms = np.empty(16)
    pairs = (
        (q, r, 1.0), (q, re, 1.0), (qe, r, 1.0), (qe, re, 1.0),
        (p, s, -1.0), (p, se, -1.0), (pe, s, -1.0), (pe, se, -1.0),
    )  # fmt: skip
    k = 0
    for u, v, sign in pairs:
        product, error, exact = _two_product(u, v)
        if not exact:
            return 2
        terms[k] = sign * product
        terms[k + 1] = sign * error
        k += 2
    return _sign_of_sum(terms)


# -- one coordinate against a cell boundary -------------------------------------------------------
@njit(cache=True, nogil=True)
def _side(
    y0: float, x0: float, y1: float, x1: float, xs: float, exact: bool, value: float, h: float
) -> int:
    """The sign of a point's y minus the half-integer h: the point is an endpoint (`exact`, its y
    is `value`) or where the segment crosses x = xs (`value` is the computed crossing); 2 when
    it cannot be told (see `_exact_side`)."""
    if exact:
        return 1 if value > h else (-1 if value < h else 0)
    bound = _bound(y0, y1, False)
    d = value - h
    if d > bound:
        return 1
    if d < -bound:
        return -1
    return _exact_side(y0, x0, y1, x1, xs, h)


@njit(cache=True, nogil=True)
def _crossing(y0: float, x0: float, y1: float, x1: float, xs: float) -> float:
    """The segment's y at x = xs (x0 < xs < x1), rounded: within `_side`'s bound of the truth."""
    return y0 + (xs - x0) * (y1 - y0) / (x1 - x0)


@njit(cache=True, nogil=True)
def _bound(y0: float, y1: float, exact: bool) -> float:
    """How far a computed crossing may be from the true one (0 for an endpoint), doubled."""
    return 0.0 if exact else 2.0 * ((abs(y0) + abs(y1 - y0)) * _FILTER + _FLOOR)


@njit(cache=True, nogil=True)
def _inside_row(value: float, bound: float) -> int:
    """The k whose open extent (k - 0.5, k + 0.5) surely holds the true value (the computed one
    is farther than `bound` from both its ends), else -2**62: then compare exactly."""
    k = math.floor(value + 0.5)
    if value - (k - 0.5) > bound and (k + 0.5) - value > bound:
        return int(k)
    return -(2**62)


@njit(cache=True, nogil=True)
def _first_index(
    y0: float, x0: float, y1: float, x1: float, xs: float, exact: bool, value: float,
    strict: bool, top: int,
) -> int:  # fmt: skip
    """The smallest k in 0..top with k + 0.5 >= the point's y (k + 0.5 > it when `strict`);
    `top` when there is none in 0..top - 1; -2 when undecided."""
    k = _inside_row(value, _bound(y0, y1, exact))
    if k != -(2**62):  # strictly inside row k: the answer either way
        return min(max(k, 0), top)

    def holds(k: int) -> int:
        side = _side(y0, x0, y1, x1, xs, exact, value, k + 0.5)
        if side == 2:
            return 2
        return 1 if (side < 0 or (side == 0 and not strict)) else 0

    k = int(min(max(math.floor(value), 0.0), float(top)))
    while k > 0:
        below = holds(k - 1)
        if below == 2:
            return -2
        if below == 0:
            break
        k -= 1
    while k < top:
        here = holds(k)
        if here == 2:
            return -2
        if here == 1:
            break
        k += 1
    return k


@njit(cache=True, nogil=True)
def _last_index(
    y0: float, x0: float, y1: float, x1: float, xs: float, exact: bool, value: float,
    strict: bool, top: int,
) -> int:  # fmt: skip
    """The largest k in -1..top with k - 0.5 <= the point's y (k - 0.5 < it when `strict`), -1
    when none in 0..top; -2 when undecided."""
    k = _inside_row(value, _bound(y0, y1, exact))
    if k != -(2**62):
        return min(max(k, -1), top)

    def holds(k: int) -> int:
        side = _side(y0, x0, y1, x1, xs, exact, value, k - 0.5)
        if side == 2:
            return 2
        return 1 if (side > 0 or (side == 0 and not strict)) else 0

    k = int(min(max(math.floor(value + 1.0), -1.0), float(top)))
    while k < top:
        above = holds(k + 1)
        if above == 2:
            return -2
        if above == 0:
            break
        k += 1
    while k > -1:
        here = holds(k)
        if here == 2:
            return -2
        if here == 1:
            break
        k -= 1
    return k


@njit(cache=True, nogil=True)
def _on_boundary(v: float) -> bool:
    """Whether v is exactly a cell boundary k + 0.5 (v - floor(v) is exact in the map's range)."""
    return v - math.floor(v) == 0.5


@njit(cache=True, nogil=True)
def blocked_or_outside(blocked: np.ndarray, r: int, c: int) -> bool:
    """A cell off the map counts as blocked: the map's border is a wall for every segment rule."""
    height, width = blocked.shape
    if r < 0 or c < 0 or r >= height or c >= width:
        return True
    return blocked[r, c] != 0


@njit(cache=True, nogil=True)
def _crack_across_rows(blocked: np.ndarray, k: int, c_lo: int, c_hi: int) -> bool:
    """True when, for a column in c_lo..c_hi, the cells above and below row boundary k + 0.5
    are both blocked (or outside): a segment along that boundary runs inside a wall."""
    for c in range(c_lo, c_hi + 1):
        if blocked_or_outside(blocked, k, c) and blocked_or_outside(blocked, k + 1, c):
            return True
    return False


# -- the segment rule -----------------------------------------------------------------------------
@njit(cache=True, nogil=True)
def _between(a: float, b: float, strict: bool, size: int) -> tuple[int, int]:
    """The indices (clamped to 0..size - 1) whose closed extent [k - 0.5, k + 0.5] meets [a, b],
    exact values a <= b; with `strict`, those whose open extent does (b > a, or a off a
    boundary)."""
    lo = _first_index(0.0, 0.0, 0.0, 1.0, 0.0, True, a, strict, size)
    return lo, _last_index(0.0, 0.0, 0.0, 1.0, 0.0, True, b, strict, size - 1)


@njit(cache=True, nogil=True)
def _vertical_verdict(blocked: np.ndarray, x: float, ya: float, yb: float, closed: bool) -> int:
    """The verdict on the segment x = const from ya to yb (ya <= yb; a point when equal)."""
    height, width = blocked.shape
    if not closed and _on_boundary(x):
        # along a column boundary: no cell interior is met; a crack if both sides are blocked
        if ya == yb:
            return CLEAR
        k = math.floor(x - 0.5)
        r_lo, r_hi = _between(ya, yb, True, height)
        for r in range(r_lo, r_hi + 1):
            if blocked_or_outside(blocked, r, k) and blocked_or_outside(blocked, r, k + 1):
                return BLOCKED
        return CLEAR
    c_lo, c_hi = _between(x, x, not closed, width)  # open: the one column whose interior holds x
    r_lo, r_hi = _between(ya, yb, not closed, height)
    for c in range(c_lo, c_hi + 1):
        for r in range(r_lo, r_hi + 1):
            if blocked[r, c]:
                return BLOCKED
    return CLEAR


@njit(cache=True, nogil=True)
def segment_verdict(
    blocked: np.ndarray, y0: float, x0: float, y1: float, x1: float, closed: bool
) -> int:
    """CLEAR when the segment (y0, x0)-(y1, x1) in (row, col) units keeps clear of blocked cells,
    BLOCKED when it does not, UNDECIDED when floats cannot tell (see the module docstring).

    `closed=True` is the no-corner-cutting rule, `closed=False` allows corner cutting.
    """
    height, width = blocked.shape
    if not (-0.5 <= y0 <= height - 0.5 and -0.5 <= y1 <= height - 0.5):
        return BLOCKED
    if not (-0.5 <= x0 <= width - 0.5 and -0.5 <= x1 <= width - 0.5):
        return BLOCKED
    if x0 > x1:
        x0, x1, y0, y1 = x1, x0, y1, y0
    if x0 == x1:
        return _vertical_verdict(blocked, x0, min(y0, y1), max(y0, y1), closed)
    # columns reached: (closed) c + 0.5 >= x0 and c - 0.5 <= x1; (open) strictly
    c_lo, c_hi = _between(x0, x1, not closed, width)
    if not closed and y0 == y1 and _on_boundary(y0):
        # along a row boundary: no cell interior is met; a crack if both sides are blocked
        if _crack_across_rows(blocked, math.floor(y0 - 0.5), c_lo, c_hi):
            return BLOCKED
        return CLEAR
    rising = y1 >= y0
    for c in range(c_lo, c_hi + 1):
        # the segment's y at both ends of its part in column c: an endpoint, or a crossing
        a_end, b_end = x0 >= c - 0.5, x1 <= c + 0.5
        xa, xb = (x0 if a_end else c - 0.5), (x1 if b_end else c + 0.5)
        ya = y0 if a_end else _crossing(y0, x0, y1, x1, xa)
        yb = y1 if b_end else _crossing(y0, x0, y1, x1, xb)
        if rising:
            low_x, low_end, low_y, high_x, high_end, high_y = xa, a_end, ya, xb, b_end, yb
        else:
            low_x, low_end, low_y, high_x, high_end, high_y = xb, b_end, yb, xa, a_end, ya
        # rows reached: (closed) r + 0.5 >= low and r - 0.5 <= high; (open) strictly
        r_lo = _first_index(y0, x0, y1, x1, low_x, low_end, low_y, not closed, height)
        r_hi = _last_index(y0, x0, y1, x1, high_x, high_end, high_y, not closed, height - 1)
        if r_lo == -2 or r_hi == -2:
            return UNDECIDED
        for r in range(r_lo, r_hi + 1):
            if blocked[r, c]:
                return BLOCKED
    return CLEAR


@njit(cache=True, nogil=True)
def segment_surely_clear(
    blocked: np.ndarray, y0: float, x0: float, y1: float, x1: float, closed: bool
) -> bool:
    """`segment_verdict(...) == CLEAR`, for compiled callers: exact, except that a segment floats
    cannot decide counts as not clear (the shortcut then keeps a point more; the any-angle
    optimum's lattice points are always decided)."""
    return segment_verdict(blocked, y0, x0, y1, x1, closed) == CLEAR


def segment_clear(
    blocked: np.ndarray, y0: float, x0: float, y1: float, x1: float, closed: bool
) -> bool:
    """True when the segment (y0, x0)-(y1, x1) in (row, col) units keeps clear of blocked cells,
    exactly, for any float endpoints: compiled, and in rational arithmetic what floats cannot
    decide. `closed=True` is the no-corner-cutting rule, `closed=False` allows corner cutting.
    """
    verdict = segment_verdict(blocked, y0, x0, y1, x1, closed)
    if verdict == UNDECIDED:
        return exact_segment_clear(blocked, y0, x0, y1, x1, closed)
    return verdict == CLEAR


@njit(cache=True, nogil=True)
def _first_unclear(blocked: np.ndarray, path: np.ndarray, closed: bool, start: int) -> tuple:
    """(i, verdict) of the first segment from `start` on that is not CLEAR, or (-1, CLEAR)."""
    for i in range(start, path.shape[0] - 1):
        verdict = segment_verdict(
            blocked, path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1], closed
        )
        if verdict != CLEAR:
            return i, verdict
    if path.shape[0] == 1 and start == 0:
        verdict = segment_verdict(blocked, path[0, 0], path[0, 1], path[0, 0], path[0, 1], closed)
        if verdict != CLEAR:
            return 0, verdict
    return -1, CLEAR


def first_blocked_segment(blocked: np.ndarray, path: np.ndarray, closed: bool) -> int:
    """Index i of the first segment path[i]-path[i+1] that is not clear, or -1 when all are
    (a one-point path: its point). Compiled; a segment it cannot decide is decided exactly."""
    start = 0
    while True:
        index, verdict = _first_unclear(blocked, path, closed, start)
        if verdict == CLEAR:
            return -1
        if verdict == BLOCKED:
            return int(index)
        a, b = path[index], path[min(index + 1, len(path) - 1)]
        if not exact_segment_clear(blocked, a[0], a[1], b[0], b[1], closed):
            return int(index)
        if len(path) == 1:
            return -1
        start = int(index) + 1


# -- the same rule in rational arithmetic ---------------------------------------------------------
def _span(a: Fraction, b: Fraction, closed: bool, size: int) -> range:
    """The indices (clamped to the map) whose closed or open extent [k - 1/2, k + 1/2] meets the
    interval [a, b], a <= b."""
    half = Fraction(1, 2)
    if closed:
        lo, hi = math.ceil(a - half), math.floor(b + half)
    elif a == b:
        if (a - half).denominator == 1:  # on a boundary: no interior met
            return range(0)
        lo = hi = math.floor(a + half)
    else:
        lo, hi = math.floor(a - half) + 1, math.ceil(b + half) - 1
    return range(max(lo, 0), min(hi, size - 1) + 1)


def exact_segment_clear(
    blocked: np.ndarray, y0: float, x0: float, y1: float, x1: float, closed: bool
) -> bool:
    """`segment_clear` in exact rational arithmetic (slow; for what floats cannot decide)."""
    height, width = blocked.shape
    ys = (Fraction(float(y0)), Fraction(float(y1)))
    xs = (Fraction(float(x0)), Fraction(float(x1)))
    half = Fraction(1, 2)
    if not all(-half <= v <= height - half for v in ys):
        return False
    if not all(-half <= v <= width - half for v in xs):
        return False
    (xa0, ya0), (xb1, yb1) = sorted(zip(xs, ys, strict=True))
    shut = blocked_or_outside.py_func
    if xa0 == xb1:
        low, high = min(ya0, yb1), max(ya0, yb1)
        if not closed and (xa0 - half).denominator == 1:
            k = math.floor(xa0 - half)
            if low == high:
                return True
            return not any(
                shut(blocked, r, k) and shut(blocked, r, k + 1)
                for r in _span(low, high, False, height)
            )
        columns = _span(xa0, xa0, closed, width)
        return not any(blocked[r, c] for c in columns for r in _span(low, high, closed, height))
    if not closed and ya0 == yb1 and (ya0 - half).denominator == 1:
        k = math.floor(ya0 - half)
        columns = _span(xa0, xb1, False, width)
        return not any(shut(blocked, k, c) and shut(blocked, k + 1, c) for c in columns)
    slope = (yb1 - ya0) / (xb1 - xa0)
    for c in _span(xa0, xb1, closed, width):
        left, right = max(xa0, c - half), min(xb1, c + half)
        ya, yb = ya0 + (left - xa0) * slope, ya0 + (right - xa0) * slope
        if any(blocked[r, c] for r in _span(min(ya, yb), max(ya, yb), closed, height)):
            return False
    return True


def blocked_u8(blocked: np.ndarray) -> np.ndarray:
    """The blocked array as contiguous uint8, the form the compiled tests take fastest."""
    return np.ascontiguousarray(blocked, dtype=np.uint8)
