"""The paper's turning operators h(theta), kept in one light module for the metrics and the ACO."""

from __future__ import annotations

# Zhang, Chen, Liu, section 4: heading change in degrees -> factor (bigger turn, smaller factor).
TURN_OPERATORS: dict[int, float] = {0: 1.0, 45: 0.9, 90: 0.7, 135: 0.5, 180: 0.1}

# The same operators as the tuple h(0), h(45), h(90), h(135), h(180) that the ACO planners take
# (`ModifiedACO.turning_operator`) and that their path cost uses.
PAPER_TURNING_OPERATOR: tuple[float, ...] = tuple(TURN_OPERATORS[a] for a in (0, 45, 90, 135, 180))

# A cusp is a heading change of more than this many degrees (issue 24's definition; the metric
# `cusps`, docs/metrics.md): on a grid path the 135 and 180 degree turns. Bench-MR's default, 60,
# would count every 90 degree grid turn too.
CUSP_THRESHOLD_DEG = 90.0
