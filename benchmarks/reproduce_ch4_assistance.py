"""Sec. 4.3's simulation of interface-aware assistance: Tables 4.3 and 4.4 and Figure 4.2.

    .venv/bin/python benchmarks/reproduce_ch4_assistance.py [--trials 100] [--seed 0]
        [--epsilon 1 1.2 1.4 1.6 1.8] [--ties first|measured] [--rotations one|every]
        [--backtrack] [--posterior interface|action] [--max-steps 500]

The old default (every choice below read the other way) is
``--epsilon 1 --ties measured --rotations every --backtrack``.

The setup the dissertation states (Sec. 4.3, 4.3.1, Table 4.2): a path-navigation task with
state s = (p_n, theta, m), p_n one of the way-points p_0 .. p_{N+1} (start, N turns, goal),
theta in {0, -pi/2, pi/2}, m one of the three modes; N in {1, 2, 3}; a sip-and-puff with
Sec. 3.1.2's f (soft puff/sip -> movePos/moveNeg, hard puff/sip -> modeNext/modePrev);
delta-plus-uniform mixtures with w_uniform in {0.1, 0.3, 0.5, 0.7} for both p(phi_i | a) and
p(phi_m | phi_i); Filtered, Corrective and no assistance; a known, deterministic optimal policy
p(a | s). Per step: a = pi(s), phi_i ~ p(phi_i | a), phi_m ~ p(phi_m | phi_i), Algorithm 2 on
phi_m, and the task-level action f^-1(output) is applied (nothing for ``"none"``).

What the dissertation leaves open, and the choices made here. Where a choice follows the
authors' released simulation (github.com/argallab/customized_interface_aware_assistance,
src/simulated_human_experiments/: generate_simulation_trials.py, simulate_trajectories.py),
it says so; that code is evidence for the reading, none of it is used here.

- The path. Segment k (p_k -> p_{k+1}) runs along x for even k and y for odd k, in a direction
  drawn per trial. "The subject was required to rotate the point robot to the target
  orientation at one of the corners" (Sec. 4.4.3): one corner, drawn from 1..N, requires a
  heading drawn from {-pi/2, pi/2} before the robot can leave it, and the rotation mode turns
  the robot there only (by pi/2, saturating at +-pi/2); elsewhere it does nothing
  (``--rotations every``: every corner requires its own heading and the robot turns anywhere,
  the old reading). movePos / moveNeg in the segment's mode and direction advance one
  way-point; any other motion leaves the state unchanged: the state only holds the path's
  way-points, and nothing in Sec. 4.3.1 takes the robot back along it, nor does the authors'
  code (``--backtrack``: in the previous segment's mode and opposite direction the robot goes
  back one way-point, the old reading). Modes {x}, {y}, {theta} in that order, bidirectional
  cyclic (``stimuli.interfaces.modes``). The first mode is random but never the mode of the
  optimal first action (Sec. 4.4.3).
- The policy: shortest paths (unit cost per step) by value iteration over the state space,
  ties broken in the order movePos, moveNeg, modeNext, modePrev. The inference knows the
  state, so p(a) = p(a | s) is a delta at pi(s).
- The inference's models are the simulated user's own (a perfect calibration).
- The posterior. Read literally, Algorithm 1 with a known deterministic policy gives
  p(a | phi_m) = delta at pi(s): entropy 0, phi_inferred = f(pi(s)) for every phi_m, and the
  noise levels could not shape Tables 4.3 and 4.4 the way they do (interventions falling with
  p(phi_i | a) noise, accuracy below 100 %). Those tables are what argmax over
  p(phi_i | phi_m) = eta p(phi_m | phi_i) sum_a p(phi_i | a) p(a | s) gives (the authors'
  code computes this posterior): a deviation is corrected when it is more likely a distortion
  (w in p(phi_m | phi_i) larger) than an intended but wrong phi_i (w in p(phi_i | a) larger).
  Below the diagonal of Table 4.4 (w_i > w_m) phi_m is then always believed, and the six
  cells match the closed form P(phi_m = f(a)) = c + (1 - c) / 4, c = (1 - w_i)(1 - w_m)
  (72.2, 58.8, 51.3 exactly); above it phi_inferred is always f(a), the table's 100.0.
  So ``--posterior interface`` (the default) uses that posterior, ``--posterior action`` the
  literal eq. 4.6.
- Ties. On the diagonal (w_i = w_m) f(a) and phi_m are exactly tied on every deviation.
  Algorithm 1 says only "a_inferred <- argmax(p(a | phi_m))"; a plain argmax (numpy's, as in
  the authors' code) returns the first tied value, so ties go by the order of Phi, here f of
  A in the order Sec. 4.4.1 lists A: clockwise mode switch (hard puff), counter-clockwise
  (hard sip), positive motion (soft puff), negative motion (soft sip), the authors' order too
  (``InterfaceAwareAssistance(ties="first")``). A deviation from a mode switch is then mostly
  corrected and one from a motion mostly not; the diagonal of Table 4.4 (92.9 ... 74.4) is
  half-way between always and never correcting at low noise and rises above half as the
  noisier users need more mode switches, which this reproduces. ``--ties measured``: ties go
  to phi_m (the library default, the old reading), which gives P(phi_m = f(a)) on the diagonal
  (85.8, 62.0, 43.7, 31.8).
- Entropy threshold. "the uncertainty of prediction, computed as the entropy H of the
  distribution, is less than a predefined threshold epsilon" (Sec. 4.2.4); Table 4.2 lists no
  epsilon. With a delta policy the posterior, and so H, is the same on every deviating step
  of a cell, so one epsilon makes each cell of Table 4.3 all or nothing, while the table has
  partial values (21.1 at (0.1, 0.3) against 27.8 % of steps deviating). The authors' code
  runs every condition with each of the normalised thresholds H / log2 |Phi| < 0.5, 0.6, 0.7,
  0.8, 0.9 and pools them. That is the default here: ``--epsilon`` takes one or more
  thresholds in bits, each condition runs ``--trials`` times per threshold, and the tables
  pool the steps (default 1, 1.2, 1.4, 1.6, 1.8 bits = 0.5 .. 0.9 of log2 4 = 2 bits;
  ``--epsilon 1``: the library default alone, the old reading). Pooling by steps weights a
  threshold by its trials' length: thresholds that never intervene make longer trials, which
  is why e.g. (0.3, 0.5) lands near 13 % rather than at 2 / 5 of the 48.8 % of deviating steps.
- Intervention: a step where Algorithm 2's output differs from phi_m; Table 4.3 is their share
  of the steps of the Filtered and Corrective trials. Accuracy (Table 4.4): the share of steps,
  over all trials, where phi_inferred = f(a), a being the simulated user's intended action.
- Figure 4.2's "state transitions": steps until the goal, a blocked or filtered step counting
  as a (self-)transition; a trial also ends after ``--max-steps`` (counted as capped).
- ``--trials`` trials per (N, assistance, w_i, w_m, epsilon); one numpy Generator seeded by
  ``--seed``.

What still differs (default run, seed 0): Table 4.3 at (0.3, 0.7) about 22 vs 24.9 and
(0.5, 0.7) about 4.7 vs 6.6, the rest within about 1 point. Those cells are pooled over
thresholds that do and do not intervene, so they depend on how much longer the trials without
interventions are, i.e. on the path model's details (how costly a wrong command is), which the
dissertation does not give. The authors' code, for one, lets the robot leave the rotation
corner without turning (its policy still turns), which would shorten the unassisted trials; with
the rotation required as Sec. 4.4.3 says, ours are longer.

Exits 1 if a trend the dissertation reports does not hold (see ``check_trends``).
"""

from __future__ import annotations

import argparse
import functools
import itertools
import math
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from stimuli.interfaces.devices import preset  # noqa: E402
from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS, ControlMapping  # noqa: E402
from stimuli.interfaces.modes import MODE_NEXT, MODE_PREV, ModeSwitching  # noqa: E402
from stimuli.interfaces.user_models import UserModel  # noqa: E402
from stimuli.shared_control.inference.interface_aware import (  # noqa: E402
    Assistance,
    InferenceResult,
    InterfaceAwareAssistance,
    Target,
    Ties,
)

NOISE = (0.1, 0.3, 0.5, 0.7)
TURNS = (1, 2, 3)
ASSISTANCE_TYPES: tuple[Assistance, ...] = ("none", "filtered", "corrective")
LABELS = {"none": "None", "filtered": "Filtered", "corrective": "Corrective"}
#: Table 4.3 (rows: w in p(phi_i|a); columns: w in p(phi_m|phi_i)), in %.
PAPER_INTERVENTIONS: dict[float, tuple[float, ...]] = {
    0.1: (5.7, 21.1, 41.0, 54.9),
    0.3: (0.0, 7.4, 13.3, 24.9),
    0.5: (0.0, 0.0, 5.6, 6.6),
    0.7: (0.0, 0.0, 0.0, 0.0),
}
#: Table 4.4, in %.
PAPER_ACCURACY: dict[float, tuple[float, ...]] = {
    0.1: (92.9, 100.0, 100.0, 100.0),
    0.3: (72.2, 82.4, 100.0, 100.0),
    0.5: (58.8, 51.3, 76.5, 100.0),
    0.7: (45.4, 40.6, 36.1, 74.4),
}
SNP = preset("sip-and-puff", "point-robot")
MAPPING: ControlMapping = SNP.mapping
SWITCHING: ModeSwitching = SNP.switching
#: The policy's tie order (movePos, moveNeg, modeNext, modePrev).
ACTIONS: tuple[str, ...] = MAPPING.task_actions
#: f with A (and so Phi) in Sec. 4.4.1's order: clockwise and counter-clockwise mode switch,
#: positive and negative motion; the support order a plain argmax breaks ties by.
LISTED_MAPPING = ControlMapping.from_dict(
    {a: MAPPING.f(a) for a in (MODE_NEXT, MODE_PREV, MOVE_POS, MOVE_NEG)}
)
#: Algorithm 2's normalised entropy thresholds H / log2 |Phi| pooled by default.
NORMALISED_THRESHOLDS = (0.5, 0.6, 0.7, 0.8, 0.9)
DEFAULT_EPSILONS = tuple(round(2.0 * t, 6) for t in NORMALISED_THRESHOLDS)  # bits, |Phi| = 4
Rotations = Literal["one", "every"]
X, Y, THETA = 0, 1, 2

State = tuple[int, int, int]  # (n: way-point index, heading in {-1, 0, 1} x pi/2, mode)


@dataclass(frozen=True)
class PathTask:
    """N turns; ``signs[k]`` is segment k's direction (+1/-1 along x for even k, y for odd);
    ``headings[k - 1]`` the heading (+1 = pi/2, -1 = -pi/2) required at turn k.

    ``rotation_corner`` None: every turn k requires ``headings[k - 1]`` and the robot turns
    anywhere. A turn index k: only turn k requires a heading, ``headings[k - 1]`` (the other
    entries are 0), and the rotation mode moves the robot there only. ``backtrack``: whether
    a move against the previous segment's direction, in its mode, goes back one way-point."""

    signs: tuple[int, ...]
    headings: tuple[int, ...]
    rotation_corner: int | None = None
    backtrack: bool = True

    @property
    def n_turns(self) -> int:
        return len(self.headings)

    def _may_leave(self, n: int, heading: int) -> bool:
        if n == 0 or (self.rotation_corner is not None and n != self.rotation_corner):
            return True
        return heading == self.headings[n - 1]

    @property
    def goal(self) -> int:
        return self.n_turns + 1

    def step(self, state: State, action: str | None) -> State:
        """The next state after task-level ``action`` (None: nothing)."""
        n, heading, mode = state
        if action is None or n == self.goal:
            return state
        if action in (MODE_NEXT, MODE_PREV):
            return (n, heading, SWITCHING.apply(mode, action))
        direction = 1 if action == MOVE_POS else -1
        if mode == THETA:
            if self.rotation_corner is not None and n != self.rotation_corner:
                return state
            return (n, max(-1, min(1, heading + direction)), mode)
        if mode == n % 2 and direction == self.signs[n] and self._may_leave(n, heading):
            return (n + 1, heading, mode)
        if self.backtrack and n >= 1 and mode == (n - 1) % 2 and direction == -self.signs[n - 1]:
            return (n - 1, heading, mode)
        return state

    def states(self) -> Iterator[State]:
        for n in range(self.goal + 1):
            for heading in (-1, 0, 1):
                for mode in (X, Y, THETA):
                    yield (n, heading, mode)


@dataclass(frozen=True)
class Solved:
    """A task's transition table, its optimal policy pi(s) and the optimal number of steps."""

    transitions: dict[tuple[State, str | None], State]
    policy: dict[State, str]
    distance: dict[State, int]


@functools.cache
def solve(task: PathTask) -> Solved:
    """Shortest paths (unit cost per step) by value iteration; pi(s) breaks ties in
    ``ACTIONS`` order. Cached: a task is one of at most 2^(2N+1) N paths."""
    states = list(task.states())
    transitions: dict[tuple[State, str | None], State] = {}
    for s in states:
        transitions[(s, None)] = s
        for a in ACTIONS:
            transitions[(s, a)] = task.step(s, a)
    dist = {s: (0 if s[0] == task.goal else len(states)) for s in states}
    changed = True
    while changed:
        changed = False
        for s in states:
            if s[0] != task.goal:
                best = 1 + min(dist[transitions[(s, a)]] for a in ACTIONS)
                if best < dist[s]:
                    dist[s], changed = best, True
    policy = {
        s: next(a for a in ACTIONS if dist[transitions[(s, a)]] == dist[s] - 1)
        for s in states
        if s[0] != task.goal
    }
    return Solved(transitions, policy, dist)


def random_task(
    n_turns: int, rng: np.random.Generator, rotations: Rotations = "one", backtrack: bool = False
) -> PathTask:
    """Random directions and headings; ``rotations`` ``"one"``: one corner, drawn uniformly
    from 1..N, requires a heading; ``"every"``: every corner does."""
    signs = tuple(int(v) for v in rng.choice((-1, 1), size=n_turns + 1))
    if rotations == "every":
        headings = tuple(int(v) for v in rng.choice((-1, 1), size=n_turns))
        return PathTask(signs, headings, None, backtrack)
    corner = int(rng.integers(1, n_turns + 1))
    heading = int(rng.choice((-1, 1)))
    headings = tuple(heading if k == corner else 0 for k in range(1, n_turns + 1))
    return PathTask(signs, headings, corner, backtrack)


@dataclass
class Tally:
    """Counts of one (w_i, w_m, assistance) condition, summed over trials, N and epsilon."""

    trials: int = 0
    steps: int = 0
    interventions: int = 0
    correct: int = 0
    capped: int = 0
    optimal_steps: int = 0
    lengths: list[int] = field(default_factory=list)


def decision_table(
    user: UserModel,
    mapping: ControlMapping,
    assistance: Assistance,
    epsilon: float,
    target: Target,
    ties: Ties,
) -> dict[tuple[str, str], InferenceResult]:
    """Algorithm 2's result for every (pi(s), phi_m): with a known state and a deterministic
    policy the prior is the one-hot vector of pi(s), so nothing else matters."""
    helper = InterfaceAwareAssistance(user, mapping, assistance, epsilon, "bits", target, ties)
    table = {}
    for i, a in enumerate(user.task_actions):
        prior = np.zeros(len(user.task_actions))
        prior[i] = 1.0
        for phi_m in user.measured_actions:
            table[(a, phi_m)] = helper.handle(phi_m, prior)
    return table


def run_trial(
    task: PathTask,
    user: UserModel,
    decisions: dict[tuple[str, str], InferenceResult],
    rng: np.random.Generator,
    max_steps: int,
    tally: Tally,
) -> None:
    solved = solve(task)
    state: State = (0, 0, int(rng.choice((Y, THETA))))  # never the first action's mode, x
    tally.optimal_steps += solved.distance[state]
    steps = 0
    while state[0] != task.goal and steps < max_steps:
        a = solved.policy[state]
        _, phi_m = user.sample(a, rng)
        result = decisions[(a, phi_m)]
        state = solved.transitions[(state, MAPPING.inverse(result.output))]
        steps += 1
        tally.interventions += result.intervened
        tally.correct += result.phi_inferred == MAPPING.f(a)
    tally.trials += 1
    tally.steps += steps
    tally.capped += state[0] != task.goal
    tally.lengths.append(steps)


@dataclass(frozen=True)
class Results:
    """Tallies per (w_i, w_m, assistance), and how the run was set up."""

    tallies: dict[tuple[float, float, str], Tally]
    trials: int
    seed: int
    epsilons: tuple[float, ...]
    target: Target
    ties: Ties
    rotations: Rotations
    backtrack: bool
    seconds: float

    def interventions(self, w_i: float, w_m: float) -> float:
        """Table 4.3's cell: % of the Filtered and Corrective steps with an intervention."""
        parts = [self.tallies[(w_i, w_m, kind)] for kind in ("filtered", "corrective")]
        return 100.0 * sum(t.interventions for t in parts) / max(1, sum(t.steps for t in parts))

    def accuracy(self, w_i: float, w_m: float) -> float:
        """Table 4.4's cell: % of all steps with phi_inferred = f(a)."""
        parts = [self.tallies[(w_i, w_m, kind)] for kind in ASSISTANCE_TYPES]
        return 100.0 * sum(t.correct for t in parts) / max(1, sum(t.steps for t in parts))

    def transitions(self, w_i: float, w_m: float, kind: str) -> float:
        """Figure 4.2's bar: mean state transitions (steps) per trial."""
        tally = self.tallies[(w_i, w_m, kind)]
        return tally.steps / max(1, tally.trials)

    def standard_error(self, w_i: float, w_m: float, kind: str) -> float:
        """The standard error of ``transitions``."""
        lengths = self.tallies[(w_i, w_m, kind)].lengths
        if len(lengths) < 2:
            return math.inf
        return float(np.std(lengths, ddof=1)) / math.sqrt(len(lengths))

    def not_above(self, w_i: float, w_m: float, low: str, high: str) -> bool:
        """Whether ``low``'s mean transitions are not significantly above ``high``'s (by more
        than three standard errors of the difference)."""
        se = math.hypot(self.standard_error(w_i, w_m, low), self.standard_error(w_i, w_m, high))
        return self.transitions(w_i, w_m, low) <= self.transitions(w_i, w_m, high) + 3.0 * se


def simulate(
    trials: int = 100,
    seed: int = 0,
    epsilons: Sequence[float] = DEFAULT_EPSILONS,
    target: Target = "interface",
    max_steps: int = 500,
    ties: Ties = "first",
    rotations: Rotations = "one",
    backtrack: bool = False,
) -> Results:
    """Run every condition of Table 4.2 ``trials`` times per entropy threshold in
    ``epsilons`` (bits), pooling the thresholds."""
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    mapping = LISTED_MAPPING if ties == "first" else MAPPING
    tallies: dict[tuple[float, float, str], Tally] = {}
    for w_i in NOISE:
        for w_m in NOISE:
            user = UserModel.mixture(mapping, w_i, w_m)
            for kind in ASSISTANCE_TYPES:
                tally = tallies.setdefault((w_i, w_m, kind), Tally())
                for epsilon in epsilons:
                    decisions = decision_table(user, mapping, kind, epsilon, target, ties)
                    for n_turns in TURNS:
                        for _ in range(trials):
                            task = random_task(n_turns, rng, rotations, backtrack)
                            run_trial(task, user, decisions, rng, max_steps, tally)
    return Results(
        tallies,
        trials,
        seed,
        tuple(epsilons),
        target,
        ties,
        rotations,
        backtrack,
        time.perf_counter() - started,
    )


def check_trends(results: Results) -> list[tuple[str, bool]]:
    """The trends Sec. 4.3.2 reports, as (description, holds) pairs.

    Tables: a step of 2 points against a trend is tolerated (sampling noise); the ends of each
    row or column must differ in the trend's direction. Figure 4.2: one assistance type may
    exceed the next by at most three standard errors of the difference, since where the
    assistance never intervenes (high p(phi_i|a) noise) the three types are the same process.
    """
    checks = []
    for w_m in NOISE:
        acc = [results.accuracy(w_i, w_m) for w_i in NOISE]
        checks.append(
            (
                f"accuracy falls as p(phi_i|a) noise grows (p(phi_m|phi_i) noise {w_m})",
                all(b <= a + 2.0 for a, b in itertools.pairwise(acc)) and acc[-1] < acc[0],
            )
        )
        inter = [results.interventions(w_i, w_m) for w_i in NOISE]
        checks.append(
            (
                f"interventions do not grow with p(phi_i|a) noise (p(phi_m|phi_i) noise {w_m})",
                all(b <= a + 2.0 for a, b in itertools.pairwise(inter)),
            )
        )
    row = [results.interventions(0.1, w_m) for w_m in NOISE]
    checks.append(
        (
            "interventions grow with p(phi_m|phi_i) noise (p(phi_i|a) noise 0.1)",
            all(b >= a - 2.0 for a, b in itertools.pairwise(row)) and row[-1] > row[0],
        )
    )
    for w_i in (0.1, 0.7):
        ordered = all(
            results.not_above(w_i, w_m, "corrective", "filtered")
            and results.not_above(w_i, w_m, "filtered", "none")
            for w_m in NOISE
        )
        checks.append(
            (f"Corrective <= Filtered <= None transitions (p(phi_i|a) noise {w_i})", ordered)
        )
    gap = {
        w_i: sum(
            results.transitions(w_i, w_m, "none") - results.transitions(w_i, w_m, "corrective")
            for w_m in NOISE
        )
        for w_i in (0.1, 0.7)
    }
    checks.append(
        ("the None-Corrective gap shrinks from p(phi_i|a) noise 0.1 to 0.7", gap[0.7] < gap[0.1])
    )
    return checks


def _grid(
    title: str, ours: dict[float, list[float]], paper: dict[float, tuple[float, ...]]
) -> None:
    print(title)
    print(
        "  rows: w_uniform in p(phi_i|a); columns: w_uniform in p(phi_m|phi_i); this run / dissertation (difference)"
    )
    print(f"  {'':>6}" + "".join(f"{w:>24}" for w in NOISE))
    for w_i in NOISE:
        cells = "".join(
            f"{f'{o:5.1f} / {p:5.1f} ({o - p:+6.1f})':>24}"
            for o, p in zip(ours[w_i], paper[w_i], strict=True)
        )
        print(f"  {w_i:>6}{cells}")
    print()


def report(results: Results) -> list[tuple[str, bool]]:
    """Print Tables 4.3, 4.4 and Figure 4.2's numbers; return the trend checks."""
    n_runs = sum(t.trials for t in results.tallies.values())
    epsilons = ", ".join(f"{e:g}" for e in results.epsilons)
    print(
        f"Sec. 4.3 simulation: {results.trials} trials x {len(TURNS)} N x "
        f"{len(results.epsilons)} epsilon x {len(ASSISTANCE_TYPES)} assistance x "
        f"{len(NOISE) ** 2} noise cells = {n_runs} trials, seed {results.seed}, {results.seconds:.1f} s"
    )
    print(
        f"  posterior over {'phi_i' if results.target == 'interface' else 'a (eq. 4.6)'}; "
        f"epsilon pooled over {{{epsilons}}} bit; ties {results.ties}; "
        f"rotation at {results.rotations} corner(s); "
        f"{'backtracking' if results.backtrack else 'no backtracking'}"
    )
    print()
    _grid(
        "Table 4.3: assistive interventions, % of the Filtered and Corrective steps",
        {w_i: [results.interventions(w_i, w_m) for w_m in NOISE] for w_i in NOISE},
        PAPER_INTERVENTIONS,
    )
    _grid(
        "Table 4.4: prediction accuracy of intended commands, % of steps with phi_inferred = f(a)",
        {w_i: [results.accuracy(w_i, w_m) for w_m in NOISE] for w_i in NOISE},
        PAPER_ACCURACY,
    )
    print("Figure 4.2: mean state transitions per trial (N = 1, 2, 3 pooled)")
    print("  dissertation (no numbers in the text): Corrective < Filtered < None for a given")
    print("  p(phi_i|a) noise, with smaller differences at noise 0.7 than at 0.1")
    header = "".join(f"{LABELS[k]:>12}" for k in ASSISTANCE_TYPES)
    print(f"  {'p(phi_i|a)':>10} {'p(phi_m|phi_i)':>14}{header}{'optimal':>10}{'capped':>8}")
    for w_i in (0.1, 0.7):
        for w_m in NOISE:
            bars = "".join(f"{results.transitions(w_i, w_m, k):12.1f}" for k in ASSISTANCE_TYPES)
            tallies = [results.tallies[(w_i, w_m, k)] for k in ASSISTANCE_TYPES]
            optimal = tallies[0].optimal_steps / max(1, tallies[0].trials)
            capped = sum(t.capped for t in tallies)
            print(f"  {w_i:>10} {w_m:>14}{bars}{optimal:10.1f}{capped:8d}")
    print()
    checks = check_trends(results)
    for description, holds in checks:
        print(f"  {'ok' if holds else 'FAILED':>6}  {description}")
    return checks


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--trials", type=int, default=100, help="trials per (N, assistance, noise) condition"
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--epsilon",
        type=float,
        nargs="+",
        default=list(DEFAULT_EPSILONS),
        help="entropy thresholds in bits, each run and pooled (default: normalised 0.5..0.9 "
        "of log2 4 bits; the old reading: 1)",
    )
    parser.add_argument(
        "--ties",
        choices=("first", "measured"),
        default="first",
        help="argmax ties: first in Sec. 4.4.1's order (plain argmax) or to phi_m (old reading)",
    )
    parser.add_argument(
        "--rotations",
        choices=("one", "every"),
        default="one",
        help="the rotation is required at one corner (Sec. 4.4.3) or at every corner (old)",
    )
    parser.add_argument(
        "--backtrack",
        action="store_true",
        help="a move against the previous segment's direction goes back a way-point (old)",
    )

    parser.add_argument(
        "--posterior",
        choices=("interface", "action"),
        default="interface",
        help="argmax over p(phi_i|phi_m) (reproduces the tables) or over p(a|phi_m), eq. 4.6",
    )
    parser.add_argument("--max-steps", type=int, default=500, help="steps after which a trial ends")
    args = parser.parse_args(argv)
    if args.trials < 1 or args.max_steps < 1:
        parser.error("--trials and --max-steps must be positive")
    if not all(math.isfinite(e) and e >= 0 for e in args.epsilon):
        parser.error("--epsilon values must be non-negative numbers")
    target: Target = "interface" if args.posterior == "interface" else "task"
    results = simulate(
        args.trials,
        args.seed,
        tuple(args.epsilon),
        target,
        args.max_steps,
        args.ties,
        args.rotations,
        args.backtrack,
    )
    checks = report(results)
    return 0 if all(holds for _, holds in checks) else 1


if __name__ == "__main__":
    sys.exit(main())
