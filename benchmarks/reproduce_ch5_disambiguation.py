"""Sec. 5.3's simulations of the heuristic disambiguation (Tables 5.1, 5.2) and a request's cost.

    .venv/bin/python benchmarks/reproduce_ch5_disambiguation.py [--samples 2000] [--locations 500]
        [--commands 100] [--seed 0] [--requests 200] [--search-layouts] [--held-out-seeds 10]

``stimuli.shared_control.disambiguation.heuristic`` (Algorithm 3, eqs. 5.1-5.5) is run

1. **Table 5.1**: k* at ``--samples`` points drawn uniformly in the workspace, with C1 and C2 of
   Sec. 5.3.1 as UpdateIntent, counting X, Y, Z and NULL (all D_k equal: k* is None), on
   ``--seed`` and (rows ``s1-10``) the mean over the held-out seeds 1-10; then the layout
   search: the chosen layout's distance to the table on seed 0 (where it was chosen) and on
   the held-out seeds, next to the other 53 layouts' distances on seed 0;
2. **Table 5.2**: m* at ``--locations`` uniformly spaced points, then ``--commands`` random
   commands feasible in m* perturb the robot and m* is computed again at each perturbed
   point; the percentage of matches for n_g = 3, 4, 5;
3. **Timing**: a chapter 5 request for the 6-D arm (``robot-arm-6dof`` through
   ``Arm6Dof.task_view()``, the field of eq. 5.7 with its agreement term, head array and
   2-axis joystick modes of Fig. 5.5) with 3 and 5 goals, directly and from a
   ``LookupTable``, with the table's build time, memory and how often the two pick the same
   m*.

What the dissertation states: a 1.2 x 0.6 x 0.7 m workspace in front of the robot, 2000 uniform
samples, C1 with R = 0.3 m and C2, goals with the same orientation (a 3-D problem) "spread out
maximally along the x and z axes" (Fig. 5.2, middle column, not reproduced in the text),
500 uniformly spaced locations x 100 random commands for n_g = 3, 4, 5, w = 0.5, and that
its implementation took about 2-2.5 s per request.

What it leaves open, chosen here (options in brackets):

- **Frame.** x across the robot (the 1.2 m side), y away from it (depth, 0.6 m), z up
  (0.7 m), the box [0, 1.2] x [0, 0.6] x [0, 0.7] m as in ``reproduce_ch5_inference.py``.
- **Goals** (``GOALS``). n_g goals in a zig-zag over the full width, x evenly from 0.10 to
  1.10 m, alternately at z = 0.15 and 0.55 m, all about 0.45 m deep, the depths staggered
  within 1 cm. n_g = 4 is Table 5.1's configuration (the "Hard" task of Fig. 5.2 taken to
  be the middle one of the n_g = 3, 4, 5 configurations of Table 5.2). It was chosen as the
  closest to Table 5.1 (L1 distance over both rows, counts per 2000) on seed 0 among the 54
  layouts of this shape in ``LAYOUTS``: depth 0.30 or 0.45 m x x-range 0.10-1.10, 0.20-1.00
  or 0.30-0.90 m x z-levels 0.15/0.55, 0.10/0.60 or 0.20/0.50 m x depth spread 0.5, 1 or
  2 cm (the grid of the original choice was not recorded; this is its stated shape around the
  layout used, which the search confirms as the closest on seed 0). Every run searches the
  54 on seed 0 and scores the chosen layout on seeds 1-10 (``--held-out-seeds``), which
  the choice never saw; ``--search-layouts`` scores all 54 on the held-out seeds too and
  prints every layout's distances (about 1-2 min). The staggering matters for C2's Y column:
  C2's D_y depends only on the robot's y and the goals' depths, and with equal depths
  D_y = 0 everywhere.
- **Projection.** The module's defaults: Delta t = 0.05 s, t_b = 0.5 s, t_c = 1.5 s and the
  unit command moving 0.2 m/s (the arm's translational speed limit), so 10 cm and 30 cm of
  motion; point-like kinematics without workspace limits (as written); uniform p(t_a).
- **Table 5.1** modes {x}, {y}, {z}; k* from D_k.
- **Table 5.2** inference C2 (``--robustness-inference``; the section uses "these confidence
  functions" and C2 is the informative one); modes: every pair of axes, {x, y}, {x, z},
  {y, z} (``--modes``; ``joystick``: Fig. 5.5's translational joystick modes {x, y},
  {x, z}); locations on a 10 x 5 x 10 grid of cell centres (for another ``--locations``
  the nearest grid with the same 2:1:2 proportions); a command is a uniformly random unit
  direction in the plane of m* (+-e^k for a 1-D mode), held until the robot has moved
  ``--perturbation`` metres (default 0.05, with 0.025 and 0.10 printed too), the belief
  carried along by UpdateIntent; locations where m* is None are skipped.
- **Timing.** Hand positions uniform in a box around the goals (0.25 m beyond them, within the
  arm's workspace box), random beliefs (Dirichlet(1)), the home orientation; the table on a
  ``--spacing`` grid over the same box at the home orientation, with the uniform belief
  only (``--bins lean`` adds one leaning belief per goal). Each request is timed alone after a
  warm-up. The machine's other load moves these numbers.

Checks (exit 1 if one fails): C2 picks one dimension in most samples (> 70 %) and never NULL;
C1 gives NULL somewhere and only at samples farther than R from every goal; every Table 5.2
accuracy exceeds the chance 1 / |M|.

Randomness: ``numpy.random.default_rng(seed)`` per part (samples, commands, requests).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from stimuli.registry import REGISTRY  # noqa: E402
from stimuli.shared_control.disambiguation.heuristic import (  # noqa: E402
    BatchedConfidence,
    Disambiguator,
    Inference,
)
from stimuli.shared_control.disambiguation.lookup import LookupTable, belief_bins  # noqa: E402
from stimuli.shared_control.inference.base import FloatArray  # noqa: E402
from stimuli.shared_control.inference.dynamic_field import DynamicField  # noqa: E402
from stimuli.specs.arm6 import Arm6DofSpec  # noqa: E402

WORKSPACE = np.array([1.2, 0.6, 0.7])
SPEED = 0.2  # m/s, the arm's translational speed limit
RADIUS = 0.3  # m, C1's R in Sec. 5.3.2
TABLE_5_1 = {"C1": (579, 615, 446, 360), "C2": (1711, 93, 196, 0)}
TABLE_5_2 = {3: 89.24, 4: 87.09, 5: 86.11}
COLUMNS = ("X", "Y", "Z", "NULL")
MODE_SETS: dict[str, tuple[tuple[int, ...], ...]] = {
    "pairs": ((0, 1), (0, 2), (1, 2)),
    "joystick": ((0, 1), (0, 2)),
}
PERTURBATIONS = (0.025, 0.05, 0.10)

_DEPTHS = (0.0, 2.0 / 3.0, 1.0 / 3.0, 1.0, 1.0 / 6.0)  # fractions of the spread, staggered


@dataclass(frozen=True)
class Layout:
    """A zig-zag goal layout: x evenly over ``x_range``, alternately at the two ``z_levels``,
    about ``depth`` deep with the depths staggered within ``spread`` (m)."""

    depth: float = 0.45
    x_range: tuple[float, float] = (0.10, 1.10)
    z_levels: tuple[float, float] = (0.15, 0.55)
    spread: float = 0.01

    def goals(self, n_goals: int) -> FloatArray:
        x = np.linspace(*self.x_range, n_goals)
        y = self.depth + self.spread * np.array(_DEPTHS[:n_goals])
        z = np.where(np.arange(n_goals) % 2 == 0, *self.z_levels)
        columns: FloatArray = np.stack((x, y, z), axis=1)
        layout: FloatArray = np.round(columns, 4)
        return layout

    @property
    def label(self) -> str:
        return (
            f"y {self.depth:.2f}, x {self.x_range[0]:.2f}-{self.x_range[1]:.2f}, "
            f"z {self.z_levels[0]:.2f}/{self.z_levels[1]:.2f}, spread {100 * self.spread:.1f} cm"
        )


#: The layout used (the module docstring's choice).
CHOSEN = Layout()
#: The 54 candidates of the layout search (see the module docstring); CHOSEN is one of them.
LAYOUTS = tuple(
    Layout(depth, x_range, z_levels, spread)
    for depth in (0.30, 0.45)
    for x_range in ((0.10, 1.10), (0.20, 1.00), (0.30, 0.90))
    for z_levels in ((0.15, 0.55), (0.10, 0.60), (0.20, 0.50))
    for spread in (0.005, 0.01, 0.02)
)
#: Seeds never used to choose the layout: the held-out check of Table 5.1.
HELD_OUT_SEEDS = tuple(range(1, 11))


def goal_layout(n_goals: int) -> FloatArray:
    """The n_g goals of the module docstring: a zig-zag over x at z = 0.15 / 0.55 m."""
    return CHOSEN.goals(n_goals)


GOALS = {n: goal_layout(n) for n in (3, 4, 5)}


def disambiguator(modes: Sequence[Sequence[int]], inference: Inference) -> Disambiguator:
    """The projection of the module docstring (module defaults, 0.2 m/s, no workspace)."""
    return Disambiguator(modes, inference, speeds=[SPEED] * 3, chunk=1024)


def inference_named(name: str) -> Inference:
    if name == "c1":
        return BatchedConfidence("c1", RADIUS)
    if name == "c2":
        return BatchedConfidence("c2")
    return DynamicField(translational_dims=3)


# -- Table 5.1 -------------------------------------------------------------------------------


@dataclass
class BestDimension:
    """Table 5.1 for one confidence function: the samples, k* per sample (-1: NULL), D_k per
    sample, and the counts."""

    samples: FloatArray
    best: npt.NDArray[np.int64]
    d_k: FloatArray

    @property
    def zero(self) -> npt.NDArray[np.bool_]:
        """NULL samples where every D_k is 0 (C1's null space: no direction reaches a goal)."""
        result: npt.NDArray[np.bool_] = (self.best < 0) & np.all(self.d_k == 0.0, axis=1)
        return result

    @property
    def counts(self) -> tuple[int, int, int, int]:
        x, y, z = (int(np.count_nonzero(self.best == k)) for k in range(3))
        return x, y, z, int(np.count_nonzero(self.best < 0))


def table_5_1(samples: int, seed: int, layout: Layout = CHOSEN) -> dict[str, BestDimension]:
    """k* at ``samples`` uniform points of the workspace for C1 and C2 (same points), with
    the n_g = 4 goals of ``layout``."""
    points = np.random.default_rng(seed).uniform(0.0, 1.0, (samples, 3)) * WORKSPACE
    goals = layout.goals(4)
    out = {}
    for name in ("C1", "C2"):
        batch = disambiguator(((0,), (1,), (2,)), inference_named(name.lower())).evaluate_many(
            np.full(len(goals), 1.0 / len(goals)), points, goals
        )
        out[name] = BestDimension(points, batch.dimension, batch.d_k)
    return out


def distance_to_table_5_1(best: dict[str, BestDimension]) -> float:
    """The L1 distance of both rows (8 cells) to Table 5.1, counts scaled to 2000 samples."""
    total = 0.0
    for name, result in best.items():
        scale = 2000.0 / len(result.samples)
        total += sum(
            abs(ours * scale - paper)
            for ours, paper in zip(result.counts, TABLE_5_1[name], strict=True)
        )
    return total


@dataclass
class LayoutSearch:
    """The layout search: per layout (``LAYOUTS`` order) the distance to Table 5.1 on the
    choice seed and on each held-out seed."""

    choice_seed: int
    held_out_seeds: tuple[int, ...]
    choice: list[float]
    held_out: list[list[float]]
    chosen_counts: dict[str, list[tuple[int, int, int, int]]]  # per held-out seed

    @property
    def chosen_index(self) -> int:
        return LAYOUTS.index(CHOSEN)

    @property
    def closest_on_choice(self) -> int:
        return int(np.argmin(self.choice))

    def rank(self, distances: Sequence[float], index: int) -> int:
        """1 + how many layouts are strictly closer than ``index``."""
        return 1 + sum(d < distances[index] for d in distances)


def search_layouts(
    samples: int, choice_seed: int, held_out_seeds: Sequence[int], every_layout: bool
) -> LayoutSearch:
    """Every layout's distance on the choice seed; on the held-out seeds every layout's
    (``every_layout``) or only CHOSEN's (the others' lists are left empty)."""
    choice = [distance_to_table_5_1(table_5_1(samples, choice_seed, a)) for a in LAYOUTS]
    chosen = [table_5_1(samples, seed) for seed in held_out_seeds]
    held_out = [
        [distance_to_table_5_1(t) for t in chosen]
        if a == CHOSEN
        else [distance_to_table_5_1(table_5_1(samples, seed, a)) for seed in held_out_seeds]
        if every_layout
        else []
        for a in LAYOUTS
    ]
    counts = {name: [t[name].counts for t in chosen] for name in TABLE_5_1}
    return LayoutSearch(choice_seed, tuple(held_out_seeds), choice, held_out, counts)


def print_layout_search(search: LayoutSearch, every_layout: bool) -> None:
    """The search's summary (and with ``every_layout`` its table of all layouts)."""
    chosen = search.chosen_index
    others = [d for i, d in enumerate(search.choice) if i != chosen]
    held = search.held_out[chosen]
    seeds = search.held_out_seeds
    seed_text = f"{seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else str(seeds[0])
    closest = search.closest_on_choice
    print(
        f"\nLayout search: L1 distance to Table 5.1 (both rows, counts per 2000) of the "
        f"{len(LAYOUTS)} layouts, chosen on seed {search.choice_seed}, held-out seeds {seed_text}"
    )
    print("| layout (n_g = 4) | seed | L1 distance | rank of 54 |")
    print("|---|---|---|---|")
    print(
        f"| chosen: {CHOSEN.label} | {search.choice_seed} (choice) | "
        f"{search.choice[chosen]:.0f} | {search.rank(search.choice, chosen)} |"
    )
    if closest != chosen:
        print(
            f"| closest on seed {search.choice_seed}: {LAYOUTS[closest].label} | "
            f"{search.choice_seed} (choice) | {search.choice[closest]:.0f} | 1 |"
        )
    print(
        f"| chosen, held out | {seed_text} | mean {statistics.mean(held):.0f}, "
        f"min {min(held):.0f}, max {max(held):.0f} | |"
    )
    print(
        f"| the other {len(others)} layouts | {search.choice_seed} | min {min(others):.0f}, "
        f"median {statistics.median(others):.0f}, max {max(others):.0f} | |"
    )
    if every_layout:
        means = [statistics.mean(h) for h in search.held_out]
        rank = search.rank(means, chosen)
        winners = [int(np.argmin([h[j] for h in search.held_out])) for j in range(len(seeds))]
        print(f"| chosen, mean over held-out seeds | {seed_text} | {means[chosen]:.0f} | {rank} |")
        best_mean = int(np.argmin(means))
        print(
            f"| closest by the held-out mean: {LAYOUTS[best_mean].label} | {seed_text} | "
            f"{means[best_mean]:.0f} | 1 |"
        )
        print(
            f"  the chosen layout is the closest on {winners.count(chosen)} of {len(seeds)} "
            f"held-out seeds; the closest per held-out seed: " + ", ".join(f"#{w}" for w in winners)
        )
        print(f"\n| # | layout | seed {search.choice_seed} | held-out mean | held-out min-max |")
        print("|---|---|---|---|---|")
        for i, layout in enumerate(LAYOUTS):
            mark = " (chosen)" if i == chosen else ""
            h = search.held_out[i]
            print(
                f"| {i} | {layout.label}{mark} | {search.choice[i]:.0f} | "
                f"{statistics.mean(h):.0f} | {min(h):.0f}-{max(h):.0f} |"
            )


# -- Table 5.2 -------------------------------------------------------------------------------


def location_grid(count: int) -> FloatArray:
    """About ``count`` cell centres of a grid over the workspace in 2:1:2 proportions."""
    m = max(1, round((count / 4.0) ** (1.0 / 3.0)))
    axes = [
        (np.arange(c) + 0.5) / c * size
        for c, size in zip((2 * m, m, 2 * m), WORKSPACE, strict=True)
    ]
    grid: FloatArray = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return grid


@dataclass
class Robustness:
    """Table 5.2 for one n_g: matches of m* after the perturbation, over the locations used."""

    matches: int
    trials: int
    skipped: int

    @property
    def percent(self) -> float:
        return 100.0 * self.matches / max(self.trials, 1)


def table_5_2(
    n_goals: int,
    locations: int,
    commands: int,
    seed: int,
    modes: tuple[tuple[int, ...], ...],
    inference: str = "c2",
    perturbation: float = 0.05,
) -> Robustness:
    """Sec. 5.3.3's test for one goal configuration (see the module docstring)."""
    rng = np.random.default_rng(seed)
    goals = GOALS[n_goals]
    dis = disambiguator(modes, inference_named(inference))
    uniform = np.full(n_goals, 1.0 / n_goals)
    points = location_grid(locations)
    first = dis.evaluate_many(uniform, points, goals)
    used = first.mode >= 0
    points, best = points[used], first.mode[used]
    directions = np.zeros((len(points), commands, 3))
    angles = rng.uniform(0.0, 2.0 * math.pi, (len(points), commands))
    signs = rng.choice([-1.0, 1.0], (len(points), commands))
    for i, m in enumerate(best):
        axes = modes[m]
        if len(axes) == 1:
            directions[i, :, axes[0]] = signs[i]
        else:
            directions[i, :, axes[0]] = np.cos(angles[i])
            directions[i, :, axes[1]] = np.sin(angles[i])
    u = directions.reshape(-1, 3)
    starts = np.repeat(points, commands, axis=0)
    steps = max(1, round(perturbation / SPEED / dis.dt))
    times = np.arange(steps + 1) * dis.dt
    path = starts[None] + times[:, None, None] * SPEED * u[None]
    beliefs = np.empty((len(u), n_goals))
    for s in range(0, len(u), 4096):
        part = slice(s, s + 4096)
        start = np.broadcast_to(uniform, (len(u[part]), n_goals)).copy()
        beliefs[part] = dis.model.project(start, path[:steps, part], u[part], goals, dis.dt, None)[
            -1
        ]
    again = dis.evaluate_many(beliefs, path[-1], goals)
    matches = int(np.count_nonzero(again.mode.reshape(len(points), commands) == best[:, None]))
    return Robustness(matches, len(u), int(np.count_nonzero(~used)))


# -- timing ----------------------------------------------------------------------------------

_SIDE = [math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0]
_YAW = math.atan2(-0.22, 0.30)
_TOP = [0.0, -math.sin(_YAW / 2), math.cos(_YAW / 2), 0.0]
_TURNED = [0.6532815, -0.2705981, 0.6532815, 0.2705981]  # the side grasp turned 45 deg about z
ARM_GOALS: list[dict[str, Any]] = [
    {"name": "mug", "position": [0.45, 0.20, 0.10], "orientation": _SIDE},
    {"name": "box", "position": [0.40, -0.20, 0.10], "orientation": _TOP},
    {"name": "can", "position": [0.55, 0.00, 0.15], "orientation": _TURNED},
    {"name": "cup", "position": [0.30, 0.35, 0.20], "orientation": _TOP},
    {"name": "jar", "position": [0.35, -0.35, 0.25], "orientation": [1.0, 0.0, 0.0, 0.0]},
]


@dataclass
class Timing:
    interface: str
    n_goals: int
    n_modes: int
    direct_ms: float
    direct_p90_ms: float
    lookup_ms: float
    build_s: float
    megabytes: float
    points: int
    agree_uniform: float
    agree_live: float


def _median_ms(samples: list[float]) -> float:
    return 1e3 * statistics.median(samples)


def request_timing(
    interface: Literal["head-array", "joystick-2axis"],
    n_goals: int,
    requests: int,
    seed: int,
    spacing: float,
    bins: str,
    save: Path | None = None,
) -> Timing:
    """A chapter 5 request on the live 6-D arm world, direct and from a lookup table."""
    entry = REGISTRY["robot-arm-6dof"]
    assert entry.world is not None
    spec = Arm6DofSpec.model_validate(
        {
            "stimulusType": "robot-arm-6dof",
            "goals": ARM_GOALS[:n_goals],
            "interface": interface,
            "timeLimit": None,
        }
    )
    world = entry.world(spec)
    world.reset(seed=seed)
    view = world.task_view()  # type: ignore[attr-defined]
    box = (np.array(spec.workspace.min), np.array(spec.workspace.max))
    dis = Disambiguator.for_task(view, DynamicField(translational_dims=3), workspace=box)
    lower = np.maximum(view.goal_positions.min(axis=0) - 0.25, box[0])
    upper = np.minimum(view.goal_positions.max(axis=0) + 0.25, box[1])
    rng = np.random.default_rng(seed)
    positions = rng.uniform(lower, upper, (requests, 3))
    beliefs = rng.dirichlet(np.ones(n_goals), requests)
    q, goal_q = view.orientation, view.goal_orientations
    dis.evaluate(beliefs[0], positions[0], view.goal_positions, q, goal_q)  # warm-up
    direct, live_modes = [], []
    for p, x in zip(beliefs, positions, strict=True):
        started = time.perf_counter()
        result = dis.evaluate(p, x, view.goal_positions, q, goal_q, current_mode=view.mode)
        direct.append(time.perf_counter() - started)
        live_modes.append(result.mode)
    prototypes = belief_bins(n_goals) if bins == "lean" else None
    table = LookupTable.build(
        dis,
        view.goal_positions,
        lower,
        upper,
        spacing,
        orientation=q,
        goal_orientations=goal_q,
        beliefs=prototypes,
    )
    if save is not None:
        table.save(save)
        table = LookupTable.load(save)
    table.query(positions[0], beliefs[0])  # warm-up
    looked, agree_live = [], 0
    for p, x, m in zip(beliefs, positions, live_modes, strict=True):
        started = time.perf_counter()
        answer = table.query(x, p, current_mode=view.mode)
        looked.append(time.perf_counter() - started)
        agree_live += answer.mode == m
    uniform = np.full(n_goals, 1.0 / n_goals)
    exact = dis.evaluate_many(
        uniform,
        positions,
        view.goal_positions,
        np.broadcast_to(q, (requests, 4)),
        goal_q,
        view.mode,
    )
    agree_uniform = sum(
        table.query(x, uniform, current_mode=view.mode).mode == m
        for x, m in zip(positions, exact.mode, strict=True)
    )
    return Timing(
        interface,
        n_goals,
        len(dis.modes),
        _median_ms(direct),
        1e3 * float(np.quantile(direct, 0.9)),
        _median_ms(looked),
        table.build_seconds,
        table.nbytes / 1e6,
        int(np.prod(table.shape)),
        100.0 * agree_uniform / requests,
        100.0 * agree_live / requests,
    )


# -- main ------------------------------------------------------------------------------------


def check(failures: list[str], ok: bool, claim: str) -> None:
    print(f"  [{'ok' if ok else 'FAIL'}] {claim}")
    if not ok:
        failures.append(claim)


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--samples", type=int, default=2000, help="Table 5.1 samples")
    parser.add_argument("--locations", type=int, default=500, help="Table 5.2 locations")
    parser.add_argument("--commands", type=int, default=100, help="Table 5.2 commands each")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--modes", choices=[*MODE_SETS, "both"], default="both")
    parser.add_argument("--robustness-inference", choices=["c1", "c2", "field"], default="c2")
    parser.add_argument(
        "--perturbation", type=float, default=0.05, help="m moved by a Table 5.2 command"
    )
    parser.add_argument("--requests", type=int, default=200, help="timed requests per row")
    parser.add_argument("--spacing", type=float, default=0.05, help="lookup grid spacing, m")
    parser.add_argument("--bins", choices=["uniform", "lean"], default="uniform")
    parser.add_argument(
        "--save", type=Path, default=None, help="also save/load the 5-goal table here"
    )
    parser.add_argument("--skip-timing", action="store_true")
    parser.add_argument(
        "--search-layouts",
        action="store_true",
        help="the full layout search: every one of the 54 layouts on the held-out seeds too, "
        "and a table of all of them (~1-2 min)",
    )
    parser.add_argument(
        "--held-out-seeds",
        type=int,
        default=len(HELD_OUT_SEEDS),
        help="Table 5.1 seeds 1..N not used for the layout choice (default 10)",
    )
    args = parser.parse_args()
    failures: list[str] = []

    started = time.perf_counter()
    best = table_5_1(args.samples, args.seed)
    print(
        f"Table 5.1: best control dimension k* over {args.samples} uniform samples "
        f"(n_g = 4, seed {args.seed}, {time.perf_counter() - started:.1f} s); "
        "dissertation counts are of 2000"
    )
    scale = args.samples / 2000.0
    print("| confidence | " + " | ".join(f"{c:>4} (diss., diff)" for c in COLUMNS) + " |")
    print("|------------|" + "|".join(["-" * 20] * 4) + "|")
    for name, result in best.items():
        cells = []
        for ours, paper in zip(result.counts, TABLE_5_1[name], strict=True):
            expected = paper * scale
            cells.append(f"{ours:>4} ({expected:5.0f}, {ours - expected:+5.0f})")
        print(f"| {name:10} | " + " | ".join(cells) + " |")
    started = time.perf_counter()
    search = search_layouts(args.samples, 0, range(1, args.held_out_seeds + 1), args.search_layouts)
    seeds = search.held_out_seeds
    for name, per_seed in search.chosen_counts.items():
        means = np.mean(np.array(per_seed, dtype=float), axis=0)
        cells = []
        for ours, paper in zip(means, TABLE_5_1[name], strict=True):
            expected = paper * scale
            cells.append(f"{ours:4.0f} ({expected:5.0f}, {ours - expected:+5.0f})")
        label = f"{name} s{seeds[0]}-{seeds[-1]}"
        print(f"| {label:10} | " + " | ".join(cells) + " |")
    print(
        f"  (s{seeds[0]}-{seeds[-1]}: the chosen layout, mean counts over seeds "
        f"{seeds[0]}-{seeds[-1]}, held out: the layout was chosen on seed 0)"
    )
    print_layout_search(search, args.search_layouts)
    print(f"  ({time.perf_counter() - started:.1f} s)")
    c1, c2 = best["C1"], best["C2"]
    c2_top = max(c2.counts[:3])
    check(
        failures,
        c2_top > 0.7 * args.samples,
        f"C2 favours one dimension ({c2_top} of {args.samples})",
    )
    check(failures, c2.counts[3] == 0, "C2 is never NULL")
    zero = c1.zero
    distances = np.linalg.norm(c1.samples[:, None] - GOALS[4][None], axis=-1).min(axis=1)
    print(
        f"  C1's NULL: {int(zero.sum())} samples with every D_k = 0 (no direction reaches a goal's "
        f"R by t_c), {c1.counts[3] - int(zero.sum())} with all D_k equal but not 0 (close to a "
        "single goal, where C1's belief saturates the same way in every direction)"
    )
    check(
        failures,
        bool(zero.any()) and bool(np.all(distances[zero] > RADIUS)),
        "C1 has null spaces (all D_k = 0), only farther than R from every goal",
    )

    mode_sets = list(MODE_SETS) if args.modes == "both" else [args.modes]
    started = time.perf_counter()
    rows: dict[tuple[str, float], dict[int, Robustness]] = {}
    for name in mode_sets:
        for distance in sorted({args.perturbation, *PERTURBATIONS}):
            rows[(name, distance)] = {
                n: table_5_2(
                    n,
                    args.locations,
                    args.commands,
                    args.seed,
                    MODE_SETS[name],
                    args.robustness_inference,
                    distance,
                )
                for n in (3, 4, 5)
            }
    grid = len(location_grid(args.locations))
    print(
        f"\nTable 5.2: m* unchanged after an off-axis command in m* (%), {grid} locations x "
        f"{args.commands} commands, {args.robustness_inference.upper()}, seed {args.seed} "
        f"({time.perf_counter() - started:.1f} s)"
    )
    print(
        "| modes    | moved m | n_g = 3 (diss. 89.24) | n_g = 4 (diss. 87.09) | n_g = 5 (diss. 86.11) | skipped |"
    )
    print(
        "|----------|---------|-----------------------|-----------------------|-----------------------|---------|"
    )
    for (name, distance), by_goals in rows.items():
        cells = [
            f"{r.percent:6.2f} ({r.percent - TABLE_5_2[n]:+6.2f} pp)".ljust(21)
            for n, r in by_goals.items()
        ]
        skipped = sum(r.skipped for r in by_goals.values())
        marker = "*" if distance == args.perturbation else " "
        print(f"| {name:8} | {distance:6.3f}{marker} | " + " | ".join(cells) + f" | {skipped:7} |")
    print("  (* the headline perturbation; pp = percentage points)")
    below = [
        f"{name} n_g = {n}"
        for (name, _), by_goals in rows.items()
        for n, r in by_goals.items()
        if r.percent <= 100.0 / len(MODE_SETS[name])
    ]
    check(
        failures,
        not below,
        "every Table 5.2 accuracy is above chance 1/|M|" + (f" (not: {below})" if below else ""),
    )

    if not args.skip_timing:
        started = time.perf_counter()
        timings = []
        with tempfile.TemporaryDirectory() as folder:
            for interface in ("head-array", "joystick-2axis"):
                for n in (3, 5):
                    save = Path(folder) / "table.npz" if args.save is None else args.save
                    timings.append(
                        request_timing(
                            interface, n, args.requests, args.seed, args.spacing, args.bins, save
                        )
                    )
        print(
            f"\nA chapter 5 request on robot-arm-6dof (field of eq. 5.7, Delta t = 0.05 s, "
            f"t_b = 0.5 s, t_c = 1.5 s; {args.requests} requests per row, "
            f"{time.perf_counter() - started:.1f} s; dissertation: 2000-2500 ms)"
        )
        print(
            "| interface      | n_g | |M| | direct median ms | p90 ms | lookup median ms | build s | grid points | MB | same m* (uniform p) | same m* (live p) |"
        )
        print(
            "|----------------|-----|-----|------------------|--------|------------------|---------|-------------|----|---------------------|------------------|"
        )
        for t in timings:
            print(
                f"| {t.interface:14} | {t.n_goals:3} | {t.n_modes:3} | {t.direct_ms:16.2f} | "
                f"{t.direct_p90_ms:6.2f} | {t.lookup_ms:16.3f} | {t.build_s:7.2f} | {t.points:11} | "
                f"{t.megabytes:4.2f} | {t.agree_uniform:18.1f}% | {t.agree_live:15.1f}% |"
            )
        slow = [t for t in timings if t.direct_ms >= 10.0]
        if slow:
            print("  note: a direct request took 10 ms or more (median); see the machine's load")

    if failures:
        print(f"\n{len(failures)} check(s) failed")
        return 1
    print("\nall checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
