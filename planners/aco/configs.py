"""The ACO planners as configurations of one colony (Zhang, Chen, Liu: sections 2 and 3; MAX-MIN
Ant System, Stutzle and Hoos 2000; Ant Colony System, Dorigo and Gambardella 1997).

`ColonyPlanner` is the one colony planner, every parameter declared once below (type, default,
allowed values, meaning, and what the kernel receives for it); `ClassicACO`, `ModifiedACO`,
`MaxMinACO` and `AntColonySystem` are it with other defaults, and nothing else: a variant writes
only the fields whose default it changes (`dead_end: str = "backtrack"`), and keeps their
declarations. Each modified mechanism can be switched off on its own for ablations. docs/aco.md
has the measurements behind every choice and the generated tables of the parameters;
`antbench planners aco-modified` lists them.

A planner builds its `ColonySettings` (what `engine` runs: the kernel's fields, the setup's
parameters) once, when it is made; `solve` hands them to the engine.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, ClassVar

from antbench.maps.checks import Checker
from antbench.maps.turning import PAPER_TURNING_OPERATOR
from antbench.planners.aco.counters import METRICS
from antbench.planners.aco.settings import UNLIMITED, ColonySettings
from antbench.planners.api import Budget, Capabilities, MetricSpec, Planner, Problem, Result
from antbench.planners.errors import InvalidParameterError
from antbench.planners.parameters import Param, origin, param, parameters, targets

if TYPE_CHECKING:  # the hooks module imports numpy: not at `import antbench.planners`
    from antbench.planners.aco.hooks import ColonyTables


@dataclass(frozen=True)
class ColonyPlanner(Planner):
    """The colony planner, every parameter a declared field (see each declaration's meaning;
    docs/aco.md says what each choice does and measures it)."""

    name: ClassVar[str] = "aco"
    capabilities: ClassVar[Capabilities] = Capabilities(
        complete=False, optimal=False, continuous=False, stochastic=True
    )
    family: ClassVar[str] = "ant colony"
    iteration: ClassVar[str] = "one colony iteration: all ants walk, then the pheromone update"
    metrics: ClassVar[tuple[MetricSpec, ...]] = METRICS

    ants: int = param(
        25, "ants that walk from the start in each iteration", minimum=1, target="ants"
    )
    iterations: int = param(
        200, "colony iterations of a run (a Budget's iterations cap it)", minimum=1
    )
    alpha: float = param(
        1.0,
        "pheromone exponent: a move weighs tau^alpha * eta^beta (eq. 1)",
        minimum=0,
        target="alpha",
    )
    beta: float = param(6.0, "heuristic exponent of the move weight (eq. 1)", minimum=0)
    rho: float = param(
        0.2,
        "pheromone kept per iteration (rho_form 'residue', eq. 2) or evaporated ('evaporation')",
        above=0,
        below=1,
    )
    rho_form: str = param(
        "residue",
        "how rho reads: 'residue' tau <- rho tau + deposits (the paper), "
        "'evaporation' tau <- (1 - rho) tau + deposits",
        choices=("residue", "evaporation"),
    )
    q: float = param(
        800.0, "Q: an ant deposits Q / L_k on every move of its path (eq. 3)", above=0, target="q"
    )
    tau0: float = param(
        1.0, "initial pheromone on every edge (tau0_rule 'fixed')", above=0, target="tau0"
    )
    heuristic: str = param(
        "goal",
        "eta = 1 / d with d the move's length d_ij ('step': the paper's eq. 1) or the distance "
        "from the candidate cell to the goal ('goal': this project's choice, measured better for "
        "every colony)",
        choices=("goal", "step"),
    )
    goal_distance: float = param(
        0.5,
        "heuristic 'goal': how far the goal cell counts from itself (0.5, half the shortest "
        "move; the classic MATLAB colony's eta_goal = 100 is 0.01)",
        above=0,
    )
    turning_operator: tuple[float, ...] | None = param(
        None,
        "h(theta) at 0, 45, 90, 135, 180 degrees, multiplying eta (eq. 5)",
        size=5,
        above=0,
        maximum=1,
        none="off",
    )
    dead_end: str = param(
        "die",
        "an ant with no feasible move: 'die' ends its walk (Ant System, ACS, MAX-MIN as "
        "published), 'backtrack' steps back to its previous cell (our reading of the paper's "
        "'go back to the last point'; the cell left stays in the ant's tabu list)",
        choices={"die": False, "backtrack": True},
        target="backtrack",
    )
    max_backtrack: int | None = param(
        None,
        "steps back allowed per walk, then the ant dies (the bounded reading of stepping back)",
        type=int,
        minimum=1,
        none="as many as needed",
        none_code=UNLIMITED,
        target="max_backtrack",
    )
    mark_dead_ends: bool = param(
        False,
        "a cell where an ant found no feasible move becomes 'not to go' for all ants "
        "(never the start or goal)",
        target="mark",
    )
    mark_rule: str = param(
        "stuck",
        "which such cells are marked: 'stuck' every one (the paper's words; with backtrack, the "
        "literal step back: the cell left behind is marked), 'dead_end' only a cell with at most "
        "one open neighbour, 'pocket' a cell whose marking lengthens no route (pockets fill "
        "from their end; never cuts start from goal); the ant's own trail counts as open",
        # kernel.MARK_STUCK, MARK_DEAD_END, MARK_POCKET
        choices={"stuck": 0, "dead_end": 1, "pocket": 2},
        target="mark_rule",
    )
    mark_lifetime: int | None = param(
        None,
        "iterations a mark lasts",
        type=int,
        minimum=1,
        none="the rest of the run",
        none_code=0,
        target="mark_lifetime",
    )
    staged: bool = param(
        False, "random, roulette and greedy stages over the run (section 3)", target="staged"
    )
    stage_bounds: tuple[float, float] = param(
        (0.2, 0.8),
        "[early_end, late_start], early_end <= late_start, as fractions of the run's iterations",
        size=2,
        minimum=0,
        maximum=1,
    )
    stage_clock: str = param(
        "iterations",
        "what stage_bounds are fractions of: the run's 'iterations', or its 'budget' (the "
        "iterations or, under a time budget, the seconds, whichever comes first; a run then "
        "depends on the clock whenever it lasts past a stage's share of the seconds)",
        choices=("iterations", "budget"),
    )
    early_random: float = param(
        0.7,
        "staged: the share of uniform-random moves before early_end (else roulette)",
        minimum=0,
        maximum=1,
        target="early_random",
    )
    late_greedy: float = param(
        0.7,
        "staged: the share of most-probable moves from late_start on (else roulette)",
        minimum=0,
        maximum=1,
        target="late_greedy",
    )
    turn_weight: float = param(
        0.0,
        "w in the path cost length + w * sum(1 - h_paper(theta)) over the path's turns",
        minimum=0,
    )
    max_steps: int | None = param(
        None,
        "cap on one ant's walk, moves plus steps back (the tabu list alone bounds a walk by "
        "twice the free cells)",
        type=int,
        minimum=1,
        none="no cap",
        none_code=UNLIMITED,
        target="max_steps",
    )
    stage_draw: str = param(
        "move",
        "the stage's draw: at every 'move', or once per 'ant' (a whole walk random, greedy or "
        "roulette)",
        choices={"move": False, "ant": True},
        target="stage_per_ant",
    )
    pheromone: str = param(
        "directed",
        "deposits on the walked direction of each move ('directed'), on both ('symmetric'), or "
        "on the cells ('cell': every legal edge into each cell of the path, the start included, "
        "so that tau is one value per cell; MAACO)",
        choices={"directed": False, "symmetric": True, "cell": False},
        target="symmetric",
    )
    turn_cost_in: str = param(
        "both",
        "where turn_weight counts: the deposit and the best path ('both'), only the choice of "
        "the 'best' path, or only the 'deposit'",
        # (in the deposit's cost, in the best path's cost)
        choices={"both": (1.0, 1.0), "best": (0.0, 1.0), "deposit": (1.0, 0.0)},
    )
    deposit: str = param(
        "all",
        "which ants deposit: 'all' that reached the goal (Ant System), the 'iteration_best' one "
        "(MAX-MIN) or the 'global_best' path so far (ACS)",
        # kernel.DEPOSIT_ALL, DEPOSIT_ITERATION_BEST, DEPOSIT_GLOBAL_BEST
        choices={"all": 0, "iteration_best": 1, "global_best": 2},
        target="deposit",
    )
    global_best_every: int | None = param(
        None,
        "deposit 'iteration_best' only: every k-th iteration the best path so far deposits instead",
        type=int,
        minimum=1,
        none="never",
        none_code=0,
        target="global_best_every",
    )
    global_best_schedule: str = param(
        "fixed",
        "deposit 'iteration_best' only: 'fixed' (global_best_every), or 'stutzle': the best path "
        "since the last reset deposits every u-th iteration, u = 25, 5, 3, 2, 1 from 0, 25, 75, "
        "125, 250 iterations after it (Stutzle and Hoos)",
        choices={"fixed": False, "stutzle": True},
        target="gb_schedule",
    )
    evaporation_on: str = param(
        "all",
        "which edges evaporate: 'all', or only the 'deposited' ones (ACS's global update)",
        choices={"all": True, "deposited": False},
        target="evaporate_all",
    )
    pheromone_bounds: str = param(
        "none",
        "'mmas': tau held in [tau_min, tau_max] (MAX-MIN; needs evaporation_on 'all'), "
        "every edge at tau_max from the first path on; 'ratio': the same with tau_max = "
        "1 / (keep L_best) and tau_min = tau_max / tau_min_ratio, never reset (Winsleo, MAACO)",
        choices={"none": False, "mmas": True, "ratio": True},
        target="bounded",
    )
    tau_min_ratio: float = param(
        100.0, "pheromone_bounds 'ratio': tau_min = tau_max / tau_min_ratio", above=1
    )
    deposit_turn_q: float = param(
        0.0,
        "a second deposit term: an ant adds deposit_turn_q / T with T its path's turn cost "
        "(Winsleo's Q3 / bend sum; T = 0 deposits tau_max); needs pheromone bounds; 0 = off",
        minimum=0,
    )
    best_ties: str = param(
        "earliest",
        "among paths of equal cost (within 1e-9) the best is the 'earliest' found, or the one "
        "with 'fewer_turns' (heading changes; MAACO)",
        choices=("earliest", "fewer_turns"),
    )
    greedy_tolerance: float = param(
        0.0,
        "the greedy choice counts a candidate within this of the running maximum (true weights, "
        "candidates in the variant's order) as tied with it; 0 = exact ties (MAACO's code: 1e-9)",
        minimum=0,
    )
    uniform_below: float = param(
        0.0,
        "the roulette draws uniformly when the candidates' summed true weight is below this "
        "(MAACO's code: 1e-9); 0 = off",
        minimum=0,
    )
    p_best: float = param(
        0.05, "MAX-MIN's p_best, which sets tau_min", above=0, below=1, target="p_best"
    )
    reinit_after: int | None = param(
        None,
        "MAX-MIN (pheromone_bounds 'mmas'): reset the trails after this many iterations without "
        "a better path; without reinit_branching also when all successful ants took one path",
        type=int,
        minimum=1,
        none="never",
        none_code=0,
        target="reinit_after",
    )
    reinit_branching: float | None = param(
        None,
        "MAX-MIN: reset only once the lambda-branching factor (lambda 0.05) on the best path is "
        "at most this and reinit_after iterations passed without a better path (Stutzle and "
        "Hoos's convergence test)",
        type=float,
        minimum=1,
        none="the clock of reinit_after alone",
        none_code=0.0,
        target="reinit_branching",
    )
    trail_smoothing: float = param(
        1.0,
        "MAX-MIN: a reset moves every trail this share of the way to tau_max (1: all the way; "
        "Stutzle and Hoos's trail smoothing below 1)",
        above=0,
        maximum=1,
        target="trail_smoothing",
    )
    q0: float = param(
        0.0,
        "probability of taking the most attractive move (ACS's pseudo-random rule)",
        minimum=0,
        below=1,
        target="q0",
    )
    local_update: float = param(
        0.0,
        "ACS's xi: after every move tau <- (1 - xi) tau + xi tau0 on that edge; 0 = off",
        minimum=0,
        below=1,
        target="xi",
    )
    tau0_rule: str = param(
        "fixed",
        "tau0 as given ('fixed'), or 'nearest_neighbour': 1 / (n L_nn), n the free cells and L_nn "
        "one greedy heuristic walk's length (ACS)",
        choices={"fixed": False, "nearest_neighbour": True},
        target="tau0_nearest_neighbour",
    )
    budget_rule: str = param(
        "fixed",
        "'fixed': ants, iterations and max_steps as given; 'scaled': iterations x max(1, n / 20) "
        "and a walk capped at 64 n steps (unless max_steps is set), n the start-goal distance in "
        "moves (the rule for maps of every size, docs/aco.md 'Scale')",
        choices=("fixed", "scaled"),
    )

    def __post_init__(self) -> None:
        given_bounds = self.stage_bounds  # as given, for the error: the check stores a tuple
        super().__post_init__()  # every declared field checked and stored in its type
        check = Checker(origin(type(self)), InvalidParameterError)
        early, late = self.stage_bounds
        if early > late:
            rule = "must be [early_end, late_start] with early_end <= late_start"
            raise check.fail("stage_bounds", given_bounds, rule)
        for name, unset in (("reinit_after", None), ("reinit_branching", None),
                            ("trail_smoothing", 1.0)):  # fmt: skip
            if getattr(self, name) != unset and self.pheromone_bounds != "mmas":
                rule = 'needs pheromone_bounds="mmas" (it resets to tau_max)'
                raise check.fail(name, getattr(self, name), rule)
        if self.reinit_branching is not None and self.reinit_after is None:
            rule = "needs reinit_after (the iterations without a better path before a reset)"
            raise check.fail("reinit_branching", self.reinit_branching, rule)
        if self.deposit_turn_q > 0 and self.pheromone_bounds == "none":
            rule = "needs pheromone bounds (a path without turns deposits +inf, held at tau_max)"
            raise check.fail("deposit_turn_q", self.deposit_turn_q, rule)
        if self.pheromone_bounds != "none" and self.evaporation_on != "all":
            rule = 'needs evaporation_on="all" (the bounds follow every edge)'
            raise check.fail("pheromone_bounds", self.pheromone_bounds, rule)
        if self.global_best_every is not None and self.deposit != "iteration_best":
            rule = 'applies to deposit="iteration_best" only'
            raise check.fail("global_best_every", self.global_best_every, rule)
        if self.global_best_schedule == "stutzle" and (
            self.deposit != "iteration_best" or self.global_best_every is not None
        ):
            rule = 'needs deposit="iteration_best" and global_best_every=None (it is the schedule)'
            raise check.fail("global_best_schedule", self.global_best_schedule, rule)
        object.__setattr__(self, "_settings", self._colony_settings())

    def _colony_settings(self) -> ColonySettings:
        """The declared targets, and the kernel fields that several parameters make."""
        kernel = targets(self)
        in_deposit, in_best = _declared(type(self), "turn_cost_in").code(self.turn_cost_in)
        kernel.update(
            keep=self.rho if self.rho_form == "residue" else 1.0 - self.rho,
            turn_weight_deposit=self.turn_weight * in_deposit,
            turn_weight_best=self.turn_weight * in_best,
            use_turn=self.turning_operator is not None,
        )
        return ColonySettings(
            kernel=kernel,
            iterations=self.iterations,
            heuristic=self.heuristic,
            beta=self.beta,
            turning_operator=self.turning_operator,
            stage_bounds=self.stage_bounds,
            stage_by_time=self.stage_clock == "budget",
            goal_distance=self.goal_distance,
            hooks={
                "greedy_tolerance": self.greedy_tolerance,
                "uniform_below": self.uniform_below,
                "ratio_bounds": self.pheromone_bounds == "ratio",
                "tau_min_ratio": self.tau_min_ratio,
                "deposit_turn_q": self.deposit_turn_q,
                "cell_deposit": self.pheromone == "cell",
                "fewer_turns": self.best_ties == "fewer_turns",
            },
            scaled=self.budget_rule == "scaled",
            max_steps_set=self.max_steps is not None,
        )

    @property
    def settings(self) -> ColonySettings:
        """What the engine runs, built when the planner was made."""
        return self._settings  # type: ignore[attr-defined]

    def colony_tables(self, problem: Problem, iterations: int) -> ColonyTables | None:
        """The variant hook: per-problem tables (`antbench.planners.aco.hooks.ColonyTables`: an
        additive heuristic, a turn-cost table, initial pheromone, orientation tiers, a q0
        schedule, a candidate order) for a published variant that the fields cannot express.
        None (here): the fields alone. Override it in a subclass; it is called once per map,
        query and iteration count in a process (cached), and its tables are checked before the
        kernel runs. docs/plugins.md, "Adding an ACO variant"."""
        return None

    def prepare(self, problem: Problem) -> None:
        """The map's move and turning tables and the goal's eta^beta, into the setup cache."""
        from antbench.planners.aco.engine import prepare_colony

        variant = type(self).colony_tables is not ColonyPlanner.colony_tables
        prepare_colony(self.settings, problem, variant)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        from antbench.planners.aco.engine import solve_colony
        from antbench.planners.aco.hooks import cached_tables

        variant = None
        if type(self).colony_tables is not ColonyPlanner.colony_tables:
            variant = partial(cached_tables, self)
        return solve_colony(self.settings, problem, budget, seed, variant, self.name)


def _declared(cls: type, name: str) -> Param:
    return next(p for p in parameters(cls) if p.name == name)


@dataclass(frozen=True)
class ClassicACO(ColonyPlanner):
    """Ant System as the paper's section 2 gives it: the roulette on eq. 1's weights, eqs. 2-3 with
    rho the residue, ants that find no move die. One choice is this project's, not the paper's:
    the heuristic is the goal distance (`heuristic="goal"`; eq. 1's eta = 1/d_ij is "step",
    measured worse for every colony: docs/aco.md)."""

    name: ClassVar[str] = "aco-classic"
    standing: ClassVar[str] = "reference"


@dataclass(frozen=True)
class ModifiedACO(ColonyPlanner):
    """The paper's section 3: the turning operator (eq. 5), stepping back with shared "not to go"
    marks, the staged choice and the turn-aware length that picks the best path; each one can be
    switched off alone. Where the text leaves a choice open the defaults are this project's
    measured readings (docs/aco.md, "Readings of the paper"): unlimited steps back with the
    `pocket` mark rule, the stage drawn once per ant, the goal-distance heuristic."""

    name: ClassVar[str] = "aco-modified"
    standing: ClassVar[str] = "candidate"

    turning_operator: tuple[float, ...] | None = PAPER_TURNING_OPERATOR
    dead_end: str = "backtrack"
    mark_dead_ends: bool = True
    mark_rule: str = "pocket"
    staged: bool = True
    stage_draw: str = "ant"
    turn_weight: float = 1.0
    turn_cost_in: str = "best"


@dataclass(frozen=True)
class MaxMinACO(ColonyPlanner):
    """MAX-MIN Ant System (Stutzle and Hoos 2000) on the same colony, adapted to a 200-iteration
    run: the iteration's best ant deposits, and the best since the last reset on their growing
    schedule (every 25th iteration, then 5th, 3rd, 2nd, every); pheromone held in [tau_min,
    tau_max] with tau_max = Q / ((1 - keep) L_best) and tau_min from p_best = 0.05, started at
    tau_max and reset to it once the lambda-branching factor on the best path is at most 1.05
    and 10 iterations brought no better path. Evaporation 0.1 by the rule that an unreinforced
    trail falls below the lambda cut-off within an eighth of the run (their 0.02 suits runs of
    thousands of iterations); ants, iterations, alpha, beta and the heuristic are the shared
    ones (docs/aco.md)."""

    name: ClassVar[str] = "aco-mmas"
    standing: ClassVar[str] = "standard"

    rho: float = 0.1
    rho_form: str = "evaporation"
    q: float = 1.0
    deposit: str = "iteration_best"
    global_best_schedule: str = "stutzle"
    pheromone_bounds: str = "mmas"
    reinit_after: int | None = 10
    reinit_branching: float | None = 1.05


@dataclass(frozen=True)
class AntColonySystem(ColonyPlanner):
    """Ant Colony System (Dorigo and Gambardella 1997) on the same colony: with q0 = 0.9 an ant
    takes the most attractive move, else the roulette; every move pulls its edge back towards
    tau0 = 1 / (n L_nn) (local update, xi = 0.1); after each iteration only the best path so far
    evaporates and is reinforced, tau <- 0.9 tau + 0.1 / L_best (rho = 0.1, Q = rho). Ants,
    iterations, alpha, beta and the heuristic are the shared ones (docs/aco.md)."""

    name: ClassVar[str] = "aco-acs"
    standing: ClassVar[str] = "standard"

    rho: float = 0.1
    rho_form: str = "evaporation"
    q: float = 0.1
    deposit: str = "global_best"
    evaporation_on: str = "deposited"
    q0: float = 0.9
    local_update: float = 0.1
    tau0_rule: str = "nearest_neighbour"
