"""Sec. 4.3's simulation of interface-aware assistance: Tables 4.3 and 4.4 and Figure 4.2.

    .venv/bin/python benchmarks/reproduce_ch4_assistance.py [--trials 100] [--seed 0]
        [--epsilon 1.0] [--posterior interface|action] [--max-steps 500]

The setup the dissertation states (Sec. 4.3, 4.3.1, Table 4.2): a path-navigation task with
state s = (p_n, theta, m), p_n one of the way-points p_0 .. p_{N+1} (start, N turns, goal),
theta in {0, -pi/2, pi/2}, m one of the three modes; N in {1, 2, 3}; a sip-and-puff with
Sec. 3.1.2's f (soft puff/sip -> movePos/moveNeg, hard puff/sip -> modeNext/modePrev);
delta-plus-uniform mixtures with w_uniform in {0.1, 0.3, 0.5, 0.7} for both p(phi_i | a) and
p(phi_m | phi_i); Filtered, Corrective and no assistance; a known, deterministic optimal policy
p(a | s). Per step: a = pi(s), phi_i ~ p(phi_i | a), phi_m ~ p(phi_m | phi_i), Algorithm 2 on
phi_m, and the task-level action f^-1(output) is applied (nothing for ``"none"``).

What the dissertation leaves open, and the choices made here:

- The path. Segment k (p_k -> p_{k+1}) runs along x for even k and y for odd k, in a direction
  drawn per trial; at each turn p_k (1 <= k <= N) the robot must face a heading drawn from
  {-pi/2, pi/2} before it can leave (Sec. 4.4.3 asks for a rotation at a corner). movePos /
  moveNeg in the segment's mode and direction advance one way-point; in the previous
  segment's mode and opposite direction they go back one; any other translation leaves the
  state unchanged (the robot is held on the path). In the rotation mode they turn by pi/2,
  saturating at +-pi/2. Modes {x}, {y}, {theta} in that order, bidirectional cyclic
  (``stimuli.interfaces.modes``). The first mode is random but never the mode of the optimal
  first action (Sec. 4.4.3).
- The policy: shortest paths (unit cost per step) by value iteration over the state space,
  ties broken in the order movePos, moveNeg, modeNext, modePrev. The inference knows the
  state, so p(a) = p(a | s) is a delta at pi(s).
- The inference's models are the simulated user's own (a perfect calibration).
- The posterior. Read literally, Algorithm 1 with a known deterministic policy gives
  p(a | phi_m) = delta at pi(s): entropy 0, phi_inferred = f(pi(s)) for every phi_m, and the
  noise levels could not shape Tables 4.3 and 4.4 the way they do (interventions falling with
  p(phi_i | a) noise, accuracy below 100 %). Those tables are what argmax over
  p(phi_i | phi_m) = eta p(phi_m | phi_i) sum_a p(phi_i | a) p(a | s) gives: a deviation is
  corrected when it is more likely a distortion (w in p(phi_m | phi_i) larger) than an
  intended but wrong phi_i (w in p(phi_i | a) larger). Below the diagonal of Table 4.4
  (w_i > w_m) phi_m is then always believed, and the six cells match the closed form
  P(phi_m = f(a)) = c + (1 - c) / 4, c = (1 - w_i)(1 - w_m), within 0.2 points (72.2, 58.8,
  51.3 exactly); above it phi_inferred is always f(a), the table's 100.0.
  So ``--posterior interface`` (the default) uses that posterior, ``--posterior action`` the
  literal eq. 4.6.
- Entropy threshold: the library default epsilon = 1 bit (the dissertation states none).
  Ties in the argmax (the diagonal w_i = w_m) go to phi_m, i.e. no intervention.
- Intervention: a step where Algorithm 2's output differs from phi_m; Table 4.3 is their share
  of the steps of the Filtered and Corrective trials. Accuracy (Table 4.4): the share of steps,
  over all trials, where phi_inferred = f(a), a being the simulated user's intended action.
- Figure 4.2's "state transitions": steps until the goal, a blocked or filtered step counting
  as a (self-)transition; a trial also ends after ``--max-steps`` (counted as capped).
- ``--trials`` trials per (N, assistance, w_i, w_m); one numpy Generator seeded by ``--seed``.

Exits 1 if a trend the dissertation reports does not hold (see ``check_trends``).
"""

from __future__ import annotations

import argparse
import functools
import itertools
import math
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from stimuli.interfaces.devices import preset  # noqa: E402
from stimuli.interfaces.mapping import MOVE_POS, ControlMapping  # noqa: E402
from stimuli.interfaces.modes import MODE_NEXT, MODE_PREV, ModeSwitching  # noqa: E402
from stimuli.interfaces.user_models import UserModel  # noqa: E402
from stimuli.shared_control.inference.interface_aware import (  # noqa: E402
    DEFAULT_EPSILON_BITS,
    Assistance,
    InferenceResult,
    InterfaceAwareAssistance,
    Target,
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
ACTIONS: tuple[str, ...] = MAPPING.task_actions
X, Y, THETA = 0, 1, 2

State = tuple[int, int, int]  # (n: way-point index, heading in {-1, 0, 1} x pi/2, mode)


@dataclass(frozen=True)
class PathTask:
    """N turns; ``signs[k]`` is segment k's direction (+1/-1 along x for even k, y for odd);
    ``headings[k - 1]`` the heading (+1 = pi/2, -1 = -pi/2) required at turn k."""

    signs: tuple[int, ...]
    headings: tuple[int, ...]

    @property
    def n_turns(self) -> int:
        return len(self.headings)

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
            return (n, max(-1, min(1, heading + direction)), mode)
        if (
            mode == n % 2
            and direction == self.signs[n]
            and (n == 0 or heading == self.headings[n - 1])
        ):
            return (n + 1, heading, mode)
        if n >= 1 and mode == (n - 1) % 2 and direction == -self.signs[n - 1]:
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
    ``ACTIONS`` order. Cached: a task is one of at most 2^(2N+1) paths."""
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


def random_task(n_turns: int, rng: np.random.Generator) -> PathTask:
    signs = tuple(int(v) for v in rng.choice((-1, 1), size=n_turns + 1))
    headings = tuple(int(v) for v in rng.choice((-1, 1), size=n_turns))
    return PathTask(signs, headings)


@dataclass
class Tally:
    """Counts of one (w_i, w_m, assistance) condition, summed over trials and N."""

    trials: int = 0
    steps: int = 0
    interventions: int = 0
    correct: int = 0
    capped: int = 0
    optimal_steps: int = 0
    lengths: list[int] = field(default_factory=list)


def decision_table(
    user: UserModel, assistance: Assistance, epsilon: float, target: Target
) -> dict[tuple[str, str], InferenceResult]:
    """Algorithm 2's result for every (pi(s), phi_m): with a known state and a deterministic
    policy the prior is the one-hot vector of pi(s), so nothing else matters."""
    helper = InterfaceAwareAssistance(user, MAPPING, assistance, epsilon, "bits", target)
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
    epsilon: float
    target: Target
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
    epsilon: float = DEFAULT_EPSILON_BITS,
    target: Target = "interface",
    max_steps: int = 500,
) -> Results:
    """Run every condition of Table 4.2 ``trials`` times."""
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    tallies: dict[tuple[float, float, str], Tally] = {}
    for w_i in NOISE:
        for w_m in NOISE:
            user = UserModel.mixture(MAPPING, w_i, w_m)
            for kind in ASSISTANCE_TYPES:
                decisions = decision_table(user, kind, epsilon, target)
                tally = tallies.setdefault((w_i, w_m, kind), Tally())
                for n_turns in TURNS:
                    for _ in range(trials):
                        run_trial(random_task(n_turns, rng), user, decisions, rng, max_steps, tally)
    return Results(tallies, trials, seed, epsilon, target, time.perf_counter() - started)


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
    print(
        f"Sec. 4.3 simulation: {results.trials} trials x {len(TURNS)} N x {len(ASSISTANCE_TYPES)} "
        f"assistance x {len(NOISE) ** 2} noise cells = {n_runs} trials, seed {results.seed}, "
        f"posterior over {'phi_i' if results.target == 'interface' else 'a (eq. 4.6)'}, "
        f"epsilon {results.epsilon:g} bit, {results.seconds:.1f} s"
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
        "--epsilon", type=float, default=DEFAULT_EPSILON_BITS, help="entropy threshold, bits"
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
    target: Target = "interface" if args.posterior == "interface" else "task"
    results = simulate(args.trials, args.seed, args.epsilon, target, args.max_steps)
    checks = report(results)
    return 0 if all(holds for _, holds in checks) else 1


if __name__ == "__main__":
    sys.exit(main())
