"""Chapter 6's disambiguation metric: Fig. 6.4, the Sec. 6.4.3 validation and its cost.

    .venv/bin/python benchmarks/reproduce_ch6_disambiguation.py [--simulations 100] [--seed 0]

Part 1, Fig. 6.4 (and Fig. 6.3): the 15 x 30 grid world of Fig. 6.5 with three goals, a 1-D
sip-and-puff with bidirectional mode switching (modes Horizontal and Vertical), the policies of
value iteration (``stimuli.shared_control.autonomy.mdp``) and D(s) with lambda = 0
(``stimuli.shared_control.disambiguation.information``) for the uniform prior and for the prior
with goal C at zero. Writes ``benchmarks/out/fig6_3_policies.png`` and
``benchmarks/out/fig6_4_{uniform,no_c}.png`` (with matplotlib; skipped with a note without it)
and checks the properties Sec. 6.6 states.

Part 2, the Sec. 6.4.3 validation: 100 simulations, |G| = 3..30 in steps of 3 (10 each),
|S| = 200. For every state s, s* = argmax D over the local neighbourhood of s is compared with
the one-step ground truth, the state of the same neighbourhood with the largest expected gap
between the first and second largest entries of b_g^t after the action the user would issue
there. A match is s* being one of the ground truth's maximisers (ties within 1e-9 count, as
both criteria are flat over large regions). This is THE result: about 27 % (uniform belief)
and 45 % (Dirichlet belief) over all 100 simulations, where the dissertation reports 100 %.
The exit code is 1 unless the rate, for either belief (the text does not say which), is within
``--tolerance`` (default 5) percentage points of 100 %, so as it stands the script fails: the
validation does not reproduce. A last column uses the expected entropy reduction
E[H(b) - H(b^t)] of the one-step Bayes update as the "ground truth"; it equals eq. 6.13
analytically, so it is eq. 6.13 against itself, a consistency check of the implementation
(must be 100 %, also checked), not a reproduction of anything.

Part 3: median cost, on the 10 x 10 x 8 x 3 point-robot space (Sec. 6.7.1) with 3 to 6 goals,
of value iteration for all goals, of p(phi_m | g, s) for every state (once per trial), of D(s)
over the whole space, and of s* over the 3 x 3 neighbourhood and over the whole space (what
the autonomy's turn costs).

What the dissertation leaves open, chosen here (options in brackets):

- Fig. 6.5's grid is read as 30 columns (x) by 15 rows (y); the goal coordinates are not given,
  so A = (8, 11), B = (15, 3), C = (22, 7) are placed as the text of Sec. 6.6 requires: A left
  of B left of C in x, A above C above B in y (so "left suggests A, right C, a switch B" in
  Horizontal mode on B's column, "up A, down B, a switch C" in Vertical mode on C's row);
- MDP parameters: gamma = 0.95, cost 1 per move and per mode switch, goal reward 10,
  epsilon = 0.1 (``--epsilon``); user models: delta-plus-uniform mixtures with weight 0.1 in
  p(phi_i | a) and p(phi_m | phi_i) (``--w-internal``, ``--w-distortion``), as in Sec. 4.3.1;
- the validation's |S| = 200 is a 10 x 10 grid with the same two modes and interface; the
  goals are distinct random cells; the belief b^{t-1} is uniform or drawn from a flat
  Dirichlet (both reported); the neighbourhood is 3 x 3 cells in both modes (Sec. 6.7.3);
  lambda = 0 (the ground truth has no distance term); no goal transitions.

Randomness: one ``numpy.random.SeedSequence(seed)`` spawns a child per simulation.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from stimuli.interfaces.devices import default_mapping  # noqa: E402
from stimuli.interfaces.user_models import UserModel  # noqa: E402
from stimuli.shared_control.autonomy.mdp import GoalPolicies, GridMDP, MDPParameters  # noqa: E402
from stimuli.shared_control.disambiguation.information import (  # noqa: E402
    Disambiguation,
    expected_margin,
)
from stimuli.shared_control.inference.interface_bayes import interface_likelihoods  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.axes import Axes

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
OUT = REPO / "benchmarks" / "out"
FIG65_SHAPE = (30, 15)
FIG65_GOALS = np.array([(8, 11), (15, 3), (22, 7)])
GOAL_NAMES = ("A", "B", "C")
MODE_NAMES = ("Horizontal", "Vertical")
TIE = 1e-9
ZERO = 1e-12


@dataclass(frozen=True)
class Models:
    """The free choices shared by the three parts (module docstring)."""

    epsilon: float = 0.1
    w_internal: float = 0.1
    w_distortion: float = 0.1

    def mdp(self, shape: tuple[int, ...], periodic: tuple[bool, ...] | None = None) -> GridMDP:
        return GridMDP(
            shape, None, "bidirectional-cyclic", periodic, MDPParameters(epsilon=self.epsilon)
        )

    def user(self, mdp: GridMDP) -> UserModel:
        mapping = default_mapping("sip-and-puff", mdp.switching)
        return UserModel.mixture(mapping, self.w_internal, self.w_distortion)


# -- part 1: Fig. 6.3 and Fig. 6.4 ------------------------------------------------------------


@dataclass
class Check:
    name: str
    expected: str
    measured: str
    ok: bool


def figure_checks(
    mdp: GridMDP,
    policies: GoalPolicies,
    d_uniform: FloatArray,
    d_no_c: FloatArray,
    d_ab: FloatArray,
) -> list[Check]:
    """The properties Sec. 6.6 states, measured on the computed D(s)."""
    (ax, ay), (bx, by), (cx, cy) = (tuple(int(v) for v in g) for g in FIG65_GOALS)
    uniform = d_uniform.reshape(mdp.state_shape)
    no_c = d_no_c.reshape(mdp.state_shape)
    x = np.broadcast_to(np.arange(mdp.shape[0])[:, None], mdp.shape)
    y = np.broadcast_to(np.arange(mdp.shape[1])[None, :], mdp.shape)
    checks = []

    def maxima(grid: FloatArray) -> set[tuple[int, int]]:
        return {(int(i), int(j)) for i, j in np.argwhere(grid >= grid.max() - TIE)}

    h_max, v_max = maxima(uniform[:, :, 0]), maxima(uniform[:, :, 1])
    h_expected = {(bx, j) for j in range(mdp.shape[1]) if j != by}
    v_expected = {(i, cy) for i in range(mdp.shape[0]) if i != cx}
    checks.append(
        Check("Horizontal maxima", f"aligned with B (x = {bx})", _cells(h_max), h_max == h_expected)
    )
    checks.append(
        Check("Vertical maxima", f"aligned with C (y = {cy})", _cells(v_max), v_max == v_expected)
    )
    for prior, grid, (x_lo, x_hi), (y_lo, y_hi) in (
        ("uniform", uniform, (ax, cx), (by, ay)),
        ("C = 0", no_c, (ax, bx), (by, ay)),
    ):
        for mode, coordinate, lo, hi in ((0, x, x_lo, x_hi), (1, y, y_lo, y_hi)):
            outside = (coordinate < lo) | (coordinate > hi)
            values = grid[:, :, mode]
            worst_out = float(values[outside].max()) if outside.any() else 0.0
            least_in = float(values[~outside].min())
            axis = "x" if mode == 0 else "y"
            checks.append(
                Check(
                    f"{prior}, {MODE_NAMES[mode]}: D = 0 outside the goals' {axis} span",
                    f"0 outside {axis} in [{lo}, {hi}], > 0 inside",
                    f"max outside {worst_out:.1e}, min inside {least_in:.3f}",
                    worst_out <= ZERO and least_in > 1e-3,
                )
            )
    gap = float(np.max(np.abs(d_no_c - d_ab)))
    checks.append(
        Check(
            "C = 0 ignores goal C",
            "D equals D over goals A and B alone",
            f"max difference {gap:.1e}",
            gap <= ZERO,
        )
    )
    straight = fig63_straight_lines(mdp, policies)
    checks.append(
        Check(
            "Fig. 6.3 policies",
            "straight lines, fewest mode switches",
            f"{straight} of {mdp.n_states * 3} rollouts",
            straight == mdp.n_states * 3,
        )
    )
    return checks


def _cells(cells: set[tuple[int, int]]) -> str:
    xs, ys = sorted({c[0] for c in cells}), sorted({c[1] for c in cells})
    return f"{len(cells)} states, x in {_span(xs)}, y in {_span(ys)}"


def _span(values: list[int]) -> str:
    return str(values[0]) if len(values) == 1 else f"{values[0]}..{values[-1]} ({len(values)})"


def fig63_straight_lines(mdp: GridMDP, policies: GoalPolicies) -> int:
    """Rollouts of pi_optim whose moves are Manhattan-shortest and whose mode switches are the
    fewest possible (0 if the goal is on the active axis' line, else 1 with two modes)."""
    good = 0
    for g, goal in enumerate(policies.goals):
        for start in range(mdp.n_states):
            actions = [a for _, a in mdp.rollout(policies, g, start)[:-1]]
            switches = sum(a.startswith("mode") for a in actions)
            delta = np.abs(mdp.locations[start] - goal)
            other = delta[1 - mdp.mode_axes[int(mdp.modes[start])]]
            fewest = 1 if other > 0 else 0
            good += len(actions) - switches == int(delta.sum()) and switches == fewest
    return good


def write_figures(mdp: GridMDP, policies: GoalPolicies, maps: dict[str, FloatArray]) -> list[Path]:
    """Fig. 6.3's policies and Fig. 6.4's heat maps as PNG files under ``OUT``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    OUT.mkdir(parents=True, exist_ok=True)
    written = []
    extent = (-0.5, mdp.shape[0] - 0.5, -0.5, mdp.shape[1] - 0.5)
    for key, title in (("uniform", "uniform prior"), ("no_c", "p(C) = 0")):
        grid = maps[key].reshape(mdp.state_shape)
        fig, axes = plt.subplots(1, 2, figsize=(11, 3.4), constrained_layout=True)
        vmax = float(grid.max())
        for mode, ax in enumerate(axes):
            image = ax.imshow(
                grid[:, :, mode].T,
                origin="lower",
                extent=extent,
                cmap="viridis",
                vmin=0.0,
                vmax=vmax,
            )
            _goals(ax)
            ax.set_title(f"D(s), {MODE_NAMES[mode]} mode, {title}, lambda = 0")
            ax.set_xlabel("x")
            ax.set_ylabel("y")
        fig.colorbar(image, ax=axes, label="bits")
        path = OUT / f"fig6_4_{key}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), constrained_layout=True)
    xs, ys = np.meshgrid(np.arange(mdp.shape[0]), np.arange(mdp.shape[1]), indexing="ij")
    for g in range(3):
        for mode in range(2):
            ax = axes[g, mode]
            states = np.ravel_multi_index(
                (xs.ravel(), ys.ravel(), np.full(xs.size, mode)), mdp.state_shape
            )
            best = np.argmax(policies.optimal[g, states], axis=1)
            at_goal = mdp.goal_mask(policies.goals[g])[0, states]
            sign = np.where(best == 0, 1.0, np.where(best == 1, -1.0, 0.0)) * ~at_goal
            u, v = (sign, 0 * sign) if mode == 0 else (0 * sign, sign)
            ax.quiver(
                xs.ravel(), ys.ravel(), u, v, angles="xy", scale_units="xy", scale=1.4, width=0.004
            )
            switch = (best >= 2) & ~at_goal
            ax.plot(xs.ravel()[switch], ys.ravel()[switch], "o", ms=2.5, color="tab:orange")
            _goals(ax)
            ax.set_title(f"pi_optim, goal {GOAL_NAMES[g]}, {MODE_NAMES[mode]} (dots: switch)")
            ax.set_xlim(extent[:2])
            ax.set_ylim(extent[2:])
            ax.set_aspect("equal")
    path = OUT / "fig6_3_policies.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    written.append(path)
    return written


def _goals(ax: Axes) -> None:
    for name, (gx, gy) in zip(GOAL_NAMES, FIG65_GOALS, strict=True):
        ax.plot(gx, gy, "s", ms=7, mfc="none", mec="red")
        ax.annotate(name, (gx, gy), xytext=(4, 4), textcoords="offset points", color="red")


def part1(models: Models) -> bool:
    mdp = models.mdp(FIG65_SHAPE)
    user = models.user(mdp)
    policies = mdp.solve(FIG65_GOALS)
    dis = Disambiguation.from_policies(mdp, policies, user, lam=0.0)
    d_uniform = dis.metric(np.full(3, 1 / 3))
    d_no_c = dis.metric([0.5, 0.5, 0.0])
    two = Disambiguation.from_policies(mdp, mdp.solve(FIG65_GOALS[:2]), user, lam=0.0)
    d_ab = two.metric([0.5, 0.5])
    goals = ", ".join(
        f"{n} ({x}, {y})" for n, (x, y) in zip(GOAL_NAMES, FIG65_GOALS.tolist(), strict=True)
    )
    print(
        f"Fig. 6.4: D(s) on the 15 x 30 grid world, goals {goals}, lambda = 0 (value "
        f"iteration: {policies.iterations} sweeps, converged {policies.converged})"
    )
    checks = figure_checks(mdp, policies, d_uniform, d_no_c, d_ab)
    width = max(len(c.name) for c in checks)
    print(f"| {'property (Sec. 6.6)':{width}} | {'dissertation':44} | {'measured':50} | ok |")
    print(f"|{'-' * (width + 2)}|{'-' * 46}|{'-' * 52}|----|")
    for c in checks:
        mark = "yes" if c.ok else "NO"
        print(f"| {c.name:{width}} | {c.expected:44} | {c.measured:50} | {mark:3}|")
    h_top = float(d_uniform.reshape(mdp.state_shape)[:, :, 0].max())
    print(f"max D: {h_top:.3f} bits (log2 3 = {np.log2(3):.3f} for noise-free actions)")
    try:
        paths = write_figures(mdp, policies, {"uniform": d_uniform, "no_c": d_no_c})
        print("wrote " + ", ".join(str(p.relative_to(REPO)) for p in paths))
    except ImportError:
        print("matplotlib is not installed: no PNG written (pip install 'matplotlib>=3.8')")
    return all(c.ok for c in checks)


# -- part 2: the Sec. 6.4.3 validation -------------------------------------------------------


def entropy_reduction(likelihoods: FloatArray, belief: FloatArray) -> FloatArray:
    """E_{phi_m ~ p(phi_m | s)} [H(b) - H(b^t)] in bits by the explicit one-step Bayes update."""
    joint = belief[:, None, None] * likelihoods
    marginal = joint.sum(axis=0)
    posterior = joint / np.where(marginal > 0, marginal, 1.0)[None]
    logs = np.log2(np.where(posterior > 0, posterior, 1.0))
    after = -np.sum(marginal * np.sum(posterior * logs, axis=0), axis=1)
    before = -float(np.sum(belief[belief > 0] * np.log2(belief[belief > 0])))
    result: FloatArray = before - after
    return result


def matches(dis: Disambiguation, belief: FloatArray, truths: list[FloatArray]) -> list[int]:
    """For every state as the current one: whether s* is a maximiser of each ground truth."""
    hits = [0] * len(truths)
    mdp = dis.mdp
    for s in range(mdp.n_states):
        chosen = dis.best_state(s, belief).state
        domain = mdp.neighbourhood(s, dis.radius, dis.all_modes)
        for k, truth in enumerate(truths):
            values = truth[domain]
            hits[k] += bool(truth[chosen] >= values.max() - TIE)
    return hits


#: Sec. 6.4.3: "the match percentage was 100%" (100 simulations, |G| = 3..30, |S| = 200).
DISSERTATION_MATCH = 100.0
#: How far (percentage points) the ground-truth match rate may fall short of it (``--tolerance``).
TOLERANCE = 5.0


@dataclass
class ValidationRow:
    """Match rates (%) of one |G|: against the dissertation's ground truth (the gap) for a
    uniform and a Dirichlet belief, and eq. 6.13 against itself (a consistency check)."""

    n_goals: int
    simulations: int
    states: int
    gap_uniform: float
    gap_dirichlet: float
    consistency: float


@dataclass
class Validation:
    """Part 2's result. ``gap_uniform`` and ``gap_dirichlet`` are THE result: s* against the
    ground truth the dissertation states. ``consistency`` is eq. 6.13 against itself (the
    expected entropy reduction equals the mutual information analytically), 100 % by
    construction when the implementation is right; it says nothing about the dissertation."""

    rows: list[ValidationRow]
    gap_uniform: float
    gap_dirichlet: float
    consistency: float
    tolerance: float = TOLERANCE
    dissertation: float = DISSERTATION_MATCH

    @property
    def consistent(self) -> bool:
        return self.consistency == 100.0

    @property
    def reproduced(self) -> bool:
        """Within ``tolerance`` points of the dissertation's rate for either belief (Sec. 6.4.3
        does not say which belief b^{t-1} it used)."""
        best = max(self.gap_uniform, self.gap_dirichlet)
        return best >= self.dissertation - self.tolerance

    @property
    def ok(self) -> bool:
        return self.consistent and self.reproduced


def validation(
    models: Models,
    simulations: int,
    goal_counts: list[int],
    seed: int,
    side: int,
    tolerance: float = TOLERANCE,
) -> Validation:
    """The Sec. 6.4.3 validation, printed as a table, and its result."""
    mdp = models.mdp((side, side))
    user = models.user(mdp)
    per = max(1, simulations // len(goal_counts))
    children = np.random.SeedSequence(seed).spawn(per * len(goal_counts))
    print(
        f"\nSec. 6.4.3 validation: {per * len(goal_counts)} simulations, |S| = {mdp.n_states} "
        f"({side} x {side} x 2 modes), 3 x 3 neighbourhood in both modes, lambda = 0"
    )
    print(
        "match %: s* = argmax D(s) against the dissertation's ground truth (largest expected gap "
        "between the first and second maxima of b_g^t), and against eq. 6.13 itself"
    )
    print(
        "| |G| | sims | states | ground truth, uniform b | ground truth, Dirichlet b "
        "| dissertation | eq. 6.13 against itself (consistency check) |"
    )
    print(
        "|-----|------|--------|-------------------------|---------------------------|"
        "--------------|---------------------------------------------|"
    )
    totals = np.zeros(3)
    count = 0
    rows = []
    started = time.perf_counter()
    for i, n_goals in enumerate(goal_counts):
        hits = np.zeros(3)
        for k in range(per):
            rng = np.random.default_rng(children[i * per + k])
            cells = rng.choice(side * side, n_goals, replace=False)
            goals = np.stack(np.unravel_index(cells, (side, side)), axis=1)
            likelihoods = interface_likelihoods(mdp.solve(goals).policy, user, mdp.actions)
            dis = Disambiguation(mdp, goals, likelihoods, lam=0.0)
            uniform = np.full(n_goals, 1.0 / n_goals)
            drawn = rng.dirichlet(np.ones(n_goals))
            hits[0] += matches(dis, uniform, [expected_margin(likelihoods, uniform)])[0]
            hits[1:] += matches(
                dis,
                drawn,
                [expected_margin(likelihoods, drawn), entropy_reduction(likelihoods, drawn)],
            )
        n = per * mdp.n_states
        totals += hits
        count += n
        rates = 100 * hits / n
        rows.append(ValidationRow(n_goals, per, n, *(float(r) for r in rates)))
        print(_row(f"{n_goals:3}", per, n, rates))
    rates = 100 * totals / count
    gap_uniform, gap_dirichlet, consistency = (float(r) for r in rates)
    result = Validation(rows, gap_uniform, gap_dirichlet, consistency, tolerance)
    print(
        _row("all", per * len(goal_counts), count, rates)
        + f"   ({time.perf_counter() - started:.0f} s)"
    )
    verdict = "reproduced" if result.reproduced else "NOT reproduced"
    print(
        f"Result (the dissertation's ground truth): s* matches {result.gap_uniform:.1f} % "
        f"(uniform b), {result.gap_dirichlet:.1f} % (Dirichlet b) against the dissertation's "
        f"{DISSERTATION_MATCH:.0f} %: {verdict} (tolerance {tolerance:g} points, either belief)"
    )
    print(
        f"Consistency check (eq. 6.13 against itself, not a result): {result.consistency:.1f} % "
        "(must be 100)"
    )
    if not result.consistent:
        print("FAILED: s* must maximise the expected one-step entropy reduction (eq. 6.13)")
    if not result.reproduced:
        print(
            f"FAILED: the ground-truth match rate is more than {tolerance:g} points below the "
            f"dissertation's {DISSERTATION_MATCH:.0f} %"
        )
    return result


def _row(label: str, sims: int, states: int, rates: FloatArray) -> str:
    return (
        f"| {label} | {sims:4} | {states:6} | {rates[0]:23.1f} | {rates[1]:25.1f} "
        f"| {DISSERTATION_MATCH:12.0f} | {rates[2]:43.1f} |"
    )


def part2(
    models: Models,
    simulations: int,
    goal_counts: list[int],
    seed: int,
    side: int,
    tolerance: float = TOLERANCE,
) -> bool:
    return validation(models, simulations, goal_counts, seed, side, tolerance).ok


# -- part 3: cost ----------------------------------------------------------------------------


def median_us(call: Callable[[], object], repeats: int) -> float:
    call()
    costs = []
    for _ in range(repeats):
        started = time.perf_counter()
        call()
        costs.append(time.perf_counter() - started)
    return statistics.median(costs) * 1e6


def part3(models: Models, goal_counts: list[int], repeats: int, seed: int) -> bool:
    mdp = models.mdp((10, 10, 8), (False, False, True))
    user = models.user(mdp)
    rng = np.random.default_rng(seed)
    print(
        f"\nCost on the 10 x 10 x 8 x 3 point-robot space ({mdp.n_states} states, "
        f"{mdp.n_actions} actions; median of {repeats} calls, s* of {repeats * 5})"
    )
    print(
        "| goals | VI sweeps | value iteration ms | p(phi_m|g,s) ms | D(s) all states µs "
        "| s* 3 x 3 µs | s* whole space µs |"
    )
    print(
        "|-------|-----------|--------------------|-----------------|--------------------"
        "|-------------|-------------------|"
    )
    ok = True
    state = mdp.index((5, 5, 3, 0))
    for n_goals in goal_counts:
        cells = rng.choice(100, n_goals, replace=False)
        goals = np.stack([cells // 10, cells % 10, rng.integers(0, 8, n_goals)], axis=1)
        policies = mdp.solve(goals)
        ok &= policies.converged
        vi = median_us(partial(mdp.solve, goals), repeats) / 1e3
        like = median_us(
            partial(interface_likelihoods, policies.policy, user, mdp.actions), repeats
        )
        dis = Disambiguation.from_policies(mdp, policies, user, lam=1.0)
        belief = rng.dirichlet(np.ones(n_goals))
        whole = median_us(partial(dis.metric, belief), repeats * 5)
        local = median_us(partial(dis.best_state, state, belief), repeats * 5)
        glob = median_us(partial(dis.best_state, state, belief, "global"), repeats * 5)
        print(
            f"| {n_goals:5} | {policies.iterations:9} | {vi:18.2f} | {like / 1e3:15.2f} "
            f"| {whole:18.0f} | {local:11.0f} | {glob:17.0f} |"
        )
    if not ok:
        print("FAILED: value iteration did not converge")
    return ok


def _counts(text: str) -> list[int]:
    if ".." in text:
        low, rest = text.split("..")
        high, _, step = rest.partition(":")
        return list(range(int(low), int(high) + 1, int(step or 1)))
    return [int(v) for v in text.split(",")]


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    defaults = Models()
    parser.add_argument("--simulations", type=int, default=100, help="validation, in total")
    parser.add_argument("--goals", default="3..30:3", help="validation |G|: low..high:step or a,b")
    parser.add_argument(
        "--side", type=int, default=10, help="validation grid side (|S| = 2 side^2)"
    )
    parser.add_argument("--timing-goals", default="3..6", help="part 3's numbers of goals")
    parser.add_argument("--repeats", type=int, default=20, help="timed calls per row")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--tolerance",
        type=float,
        default=TOLERANCE,
        help="percentage points the validation's ground-truth match rate may fall short of the "
        "dissertation's 100 %%",
    )
    parser.add_argument("--epsilon", type=float, default=defaults.epsilon, help="eq. 6.1")
    parser.add_argument("--w-internal", type=float, default=defaults.w_internal)
    parser.add_argument("--w-distortion", type=float, default=defaults.w_distortion)
    args = parser.parse_args()
    models = Models(args.epsilon, args.w_internal, args.w_distortion)
    ok = part1(models)
    ok &= part2(models, args.simulations, _counts(args.goals), args.seed, args.side, args.tolerance)
    ok &= part3(models, _counts(args.timing_goals), args.repeats, args.seed)
    if not ok:
        print("FAILED: see above")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
