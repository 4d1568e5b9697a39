"""Sec. 5.4.3's comparison: memory-based vs recursive Bayes vs field-theoretic goal inference.

    .venv/bin/python benchmarks/reproduce_ch5_inference.py [--trials 500] [--seed 0]
        [--memory-horizon matched|all|N]

A point robot in R^3 is driven by a simulated human towards a latent goal that changes over the
trial; each scheme of ``stimuli.shared_control.inference`` sees the same positions, commands and
goals, and is scored by the fraction of trial time, excluding the ticks with u_h = 0, on which
its argmax goal is the true one (pooled over all trials). The dissertation reports 59.15 %,
87.43 % and 87.46 %. Part 2 prints each scheme's cost per update for 3 and 10 goals.

What the dissertation states, and how it is simulated here:

- point robot in R^3, 3-5 goals (n_g uniform in {3, 4, 5} per trial);
- the human "noisily optimizes a straight line towards the intended goal";
- signal dropout by randomly zeroing commands, and u_h = 0 over one random section per trial;
- "goal transitions were randomly sampled every five to eight time steps": every 5-8 steps
  (uniform) a transition of the goal's Markov chain is drawn, which mostly keeps the goal;
- tau = 10 time steps; about 615 steps per trial; 500 trials.

What it leaves open, chosen here (options in brackets):

- one time step is 1 s, so tau = 10 s is 10 steps (``--dt``);
- workspace: the 1.2 x 0.6 x 0.7 m box of Sec. 5.3.2; start and goals uniform in it, goals at
  least 0.2 m apart (``--min-separation``);
- trial length uniform in 500..730 steps (mean 615);
- a sampled transition switches to one of the other goals (uniformly) with probability 0.25
  (``--switch-prob``), so a goal is kept for about 26 steps on average;
- the command: speed 0.01 m per step (``--speed``) along the unit direction to the goal plus
  Gaussian noise of standard deviation 0.5 per axis (``--noise``), renormalised; the last step
  stops on the goal, and a human at the goal issues no command (u_h = 0);
- dropout: each command zeroed with probability 0.1 (``--dropout``); the zero section lasts
  30-90 steps (``--zero-section``) at a uniformly random place;
- the memory-based prediction's memory. [49] (Dragan & Srinivasa) scores a goal by the cost
  of the trajectory xi_{S->U} plus the cost-to-go V_g(U) against V_g(S); the dissertation only
  says Fig. 5.4 A shows "little change" while u_h = 0 "since the cost function is purely
  distance-based", and that the comparison is about how the schemes follow goal switches.
  Taken with S the trial's start (C = path length, V_g = straight-line distance), the whole
  path votes for the goals of the trial's first minutes and the prediction scores about 42 %
  (``--memory-horizon all``, the old default). Here S is the position h moves back along the
  path (``MemoryBased(horizon=h)``; updates without motion are not path samples, so zero
  sections still leave the belief unchanged, as Fig. 5.4 A shows), with h the simulated goal
  chain's expected hold time, 6.5 / 0.25 = 26 steps (``--memory-horizon matched``): the same
  knowledge of the switch time scale that recursive Bayes gets as its switch rate. It scores
  about 60 %. The number moves with h (about 77 % for h = 10, 64 % for 20, 52 % for 40), so
  it shows that a memory of one goal episode lands near 59.15 %, not that the dissertation
  used this h (``--memory-horizon N``);
- the schemes' parameters: memory-based cost_scale 10 per metre (it does not change the argmax);
  recursive Bayes with the simulated chain's switch rate, 0.25 / 6.5 per step, and the
  concentration beta of the von Mises-Fisher model fitted (maximum likelihood, seeded Monte
  Carlo) to the simulated command directions (4.3 for noise 0.5), so its model is the true one;
  field with tau = 10 steps, P = I, excitation kappa = 4 per step and R = 0.05 m. The
  dissertation gives neither kappa nor R for this simulation; they are the best on seed 1
  (trials disjoint from the default seed 0) of kappa in {1, 2, 4, 8} x R in
  {0.05, 0.1, 0.15, 0.3}. Smaller R was better for every kappa: the simulated human ignores
  proximity, and after a switch the goal just left keeps its proximity bonus. With the
  R = 0.3 m of Sec. 5.3.2 the field scores about 15 points lower (``--radius 0.3``);
- the field's simplex constraint: the dissertation only says it is enforced. The
  ``field-theoretic`` row uses ``DynamicField``'s default, the Euclidean projection onto the
  simplex (one common offset subtracted, clipped at 0; kappa and R above were chosen with
  it); the ``field, clip+renorm`` row is the same field with the authors' code's constraint
  (clip at 0, divide by the sum, ``simplex="clip-renormalise"``), scored against the same
  87.46 %. On seed 0 it scores about 1.6 points lower (87.9 vs 89.6 %, most of it at
  n_g = 5), with kappa and R left at the values chosen for the projection. The check below
  uses the default row.

Randomness: one ``numpy.random.SeedSequence(seed)`` spawns a child per trial, so the first N
trials are the same whatever ``--trials`` is.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from stimuli.shared_control.inference.base import FloatArray, GoalInference  # noqa: E402
from stimuli.shared_control.inference.dynamic_field import DynamicField  # noqa: E402
from stimuli.shared_control.inference.memory_based import MemoryBased  # noqa: E402
from stimuli.shared_control.inference.recursive_bayes import RecursiveBayes  # noqa: E402

WORKSPACE = np.array([1.2, 0.6, 0.7])
IntArray = npt.NDArray[np.int64]
DISSERTATION = {"memory-based": 59.15, "recursive Bayes": 87.43, "field-theoretic": 87.46}
#: The field with the authors' simplex constraint (clip at 0, renormalise) instead of the
#: Euclidean projection; both are scored against the dissertation's field figure.
CLIPPED = "field, clip+renorm"


@dataclass(frozen=True)
class Settings:
    """The simulation's free choices (see the module docstring)."""

    dt: float = 1.0
    speed: float = 0.01
    noise: float = 0.5
    dropout: float = 0.1
    zero_section: tuple[int, int] = (30, 90)
    switch_prob: float = 0.25
    transition_every: tuple[int, int] = (5, 8)
    length: tuple[int, int] = (500, 730)
    min_separation: float = 0.2
    excitation: float = 4.0
    radius: float = 0.05
    #: memory-based S: this many moves back; None: the trial's start; "matched": the chain's
    #: expected hold time, ``hold_time``.
    memory_horizon: int | Literal["matched"] | None = "matched"

    @property
    def hold_time(self) -> int:
        """Expected steps a goal is kept: mean(transition_every) / switch_prob, rounded
        (switch_prob > 0)."""
        return max(1, round(statistics.mean(self.transition_every) / self.switch_prob))

    @property
    def horizon(self) -> int | None:
        """The memory-based scheme's horizon in moves (None: the whole path)."""
        if self.memory_horizon != "matched":
            return self.memory_horizon
        return self.hold_time if self.switch_prob > 0.0 else None  # no switches: the whole path


@dataclass
class Trial:
    """One simulated trial: per step t the position x_r(t) after the command, u_h(t), g(t)."""

    goals: FloatArray
    positions: FloatArray
    commands: FloatArray
    intended: IntArray


def fitted_concentration(noise: float, samples: int = 200_000) -> float:
    """The maximum-likelihood vMF concentration in R^3 of directions unit(e + N(0, noise^2 I)).

    Solves coth(beta) - 1/beta = E[cos] (the mean resultant length) by bisection.
    """
    rng = np.random.default_rng(12345)
    directions = np.array([1.0, 0.0, 0.0]) + rng.normal(0.0, noise, (samples, 3))
    mean_cos = float(np.mean(directions[:, 0] / np.linalg.norm(directions, axis=1)))
    low, high = 1e-6, 1e6
    for _ in range(200):
        beta = 0.5 * (low + high)
        if 1.0 / np.tanh(beta) - 1.0 / beta < mean_cos:
            low = beta
        else:
            high = beta
    return beta


def schemes(settings: Settings) -> dict[str, Callable[[], GoalInference]]:
    """A fresh instance of each scheme, with the parameters of the module docstring."""
    per_step = settings.switch_prob / statistics.mean(settings.transition_every)
    beta = fitted_concentration(settings.noise)
    return {
        "memory-based": lambda: MemoryBased(cost_scale=10.0, horizon=settings.horizon),
        "recursive Bayes": lambda: RecursiveBayes(
            concentration=beta / settings.dt, switch_rate=per_step / settings.dt
        ),
        "field-theoretic": lambda: DynamicField(
            tau=10.0 * settings.dt,
            excitation=settings.excitation / settings.dt,
            radius=settings.radius,
        ),
        CLIPPED: lambda: DynamicField(
            tau=10.0 * settings.dt,
            excitation=settings.excitation / settings.dt,
            radius=settings.radius,
            simplex="clip-renormalise",
        ),
    }


def place_goals(rng: np.random.Generator, n_goals: int, separation: float) -> FloatArray:
    """n_goals uniform in the workspace, pairwise at least ``separation`` apart (rejection)."""
    while True:
        goals: FloatArray = rng.uniform(0.0, 1.0, (n_goals, 3)) * WORKSPACE
        gaps = np.linalg.norm(goals[:, None] - goals[None], axis=-1)
        if gaps[np.triu_indices(n_goals, 1)].min() >= separation:
            return goals


def intended_goals(rng: np.random.Generator, n_goals: int, steps: int, s: Settings) -> IntArray:
    """g(t): a Markov chain sampled every 5-8 steps, switching with probability switch_prob."""
    goal = int(rng.integers(n_goals))
    intended = np.empty(steps, dtype=np.int64)
    t = 0
    while t < steps:
        hold = int(rng.integers(s.transition_every[0], s.transition_every[1] + 1))
        intended[t : t + hold] = goal
        t += hold
        if rng.random() < s.switch_prob:
            goal = int((goal + rng.integers(1, n_goals)) % n_goals)
    return intended


def simulate(rng: np.random.Generator, s: Settings) -> Trial:
    """One trial of the noisy straight-line human (see the module docstring)."""
    n_goals = int(rng.integers(3, 6))
    steps = int(rng.integers(s.length[0], s.length[1] + 1))
    goals = place_goals(rng, n_goals, s.min_separation)
    intended = intended_goals(rng, n_goals, steps, s)
    present = rng.random(steps) >= s.dropout
    zero = int(rng.integers(s.zero_section[0], s.zero_section[1] + 1))
    begin = int(rng.integers(0, steps - zero))
    present[begin : begin + zero] = False
    noise = rng.normal(0.0, s.noise, (steps, 3))
    x = rng.uniform(0.0, 1.0, 3) * WORKSPACE
    positions = np.empty((steps, 3))
    commands = np.zeros((steps, 3))
    step_length = s.speed * s.dt
    for t in range(steps):
        offset = goals[intended[t]] - x
        distance = float(np.linalg.norm(offset))
        if present[t] and distance > 0.0:
            if distance <= step_length:
                commands[t] = offset / s.dt
            else:
                direction = offset / distance + noise[t]
                commands[t] = s.speed * direction / np.linalg.norm(direction)
        x = x + commands[t] * s.dt
        positions[t] = x
    return Trial(goals, positions, commands, intended)


@dataclass
class Score:
    correct: int = 0
    counted: int = 0

    @property
    def percent(self) -> float:
        return 100.0 * self.correct / max(self.counted, 1)


def score_trial(trial: Trial, make: Callable[[], GoalInference], dt: float) -> tuple[int, int]:
    """(ticks with u_h != 0 whose argmax is the true goal, ticks with u_h != 0)."""
    scheme = make()
    scheme.reset(len(trial.goals))
    correct = counted = 0
    for t in range(len(trial.commands)):
        belief = scheme.update(trial.positions[t], trial.commands[t], trial.goals, dt)
        if trial.commands[t].any():
            counted += 1
            correct += int(np.argmax(belief)) == int(trial.intended[t])
    return correct, counted


@dataclass
class Results:
    """Pooled accuracy per scheme, overall and per n_g, and what the trials looked like."""

    overall: dict[str, Score]
    by_goals: dict[int, dict[str, Score]]
    trials_by_goals: dict[int, int]
    mean_length: float
    excluded: float


def run(trials: int, seed: int, settings: Settings) -> Results:
    makers = schemes(settings)
    overall = {name: Score() for name in makers}
    by_goals: dict[int, dict[str, Score]] = {n: {k: Score() for k in makers} for n in (3, 4, 5)}
    counts = dict.fromkeys(by_goals, 0)
    lengths, silent = [], 0
    for child in np.random.SeedSequence(seed).spawn(trials):
        trial = simulate(np.random.default_rng(child), settings)
        n_goals = len(trial.goals)
        counts[n_goals] += 1
        lengths.append(len(trial.commands))
        silent += int(np.count_nonzero(~trial.commands.any(axis=1)))
        for name, make in makers.items():
            correct, counted = score_trial(trial, make, settings.dt)
            for score in (overall[name], by_goals[n_goals][name]):
                score.correct += correct
                score.counted += counted
    return Results(
        overall, by_goals, counts, statistics.mean(lengths), 100.0 * silent / sum(lengths)
    )


def update_cost(make: Callable[[], GoalInference], n_goals: int, updates: int = 2000) -> float:
    """Median over 5 runs of the mean microseconds per ``update`` (random states, dt = 1/60)."""
    rng = np.random.default_rng(n_goals)
    goals = rng.uniform(0.0, 1.0, (n_goals, 3)) * WORKSPACE
    positions = rng.uniform(0.0, 1.0, (updates, 3)) * WORKSPACE
    commands = rng.normal(0.0, 1.0, (updates, 3))
    runs = []
    for _ in range(5):
        scheme = make()
        scheme.reset(n_goals)
        started = time.perf_counter()
        for x, u in zip(positions, commands, strict=True):
            scheme.update(x, u, goals, 1 / 60)
        runs.append((time.perf_counter() - started) / updates * 1e6)
    return statistics.median(runs)


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    defaults = Settings()
    parser.add_argument("--trials", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--dt", type=float, default=defaults.dt, help="seconds per time step")
    parser.add_argument("--speed", type=float, default=defaults.speed, help="m per second")
    parser.add_argument("--noise", type=float, default=defaults.noise)
    parser.add_argument("--dropout", type=float, default=defaults.dropout)
    parser.add_argument("--switch-prob", type=float, default=defaults.switch_prob)
    parser.add_argument("--min-separation", type=float, default=defaults.min_separation)
    parser.add_argument(
        "--zero-section", default="30,90", help="min,max steps of the u_h = 0 section"
    )
    parser.add_argument(
        "--excitation", type=float, default=defaults.excitation, help="field kappa per step"
    )
    parser.add_argument("--radius", type=float, default=defaults.radius, help="field R in m")
    parser.add_argument(
        "--memory-horizon",
        default="matched",
        help="memory-based: S is the position this many moves back; 'matched' (default): the "
        "goal chain's expected hold time; 'all': the trial's start (the old reading)",
    )
    args = parser.parse_args()
    horizon: int | Literal["matched"] | None
    if args.memory_horizon in ("matched", "all"):
        horizon = "matched" if args.memory_horizon == "matched" else None
    elif args.memory_horizon.isdigit() and int(args.memory_horizon) >= 1:
        horizon = int(args.memory_horizon)
    else:
        parser.error("--memory-horizon must be 'matched', 'all' or a positive integer")
    low, high = (int(v) for v in args.zero_section.split(","))
    settings = Settings(
        dt=args.dt,
        speed=args.speed,
        noise=args.noise,
        dropout=args.dropout,
        zero_section=(low, high),
        switch_prob=args.switch_prob,
        min_separation=args.min_separation,
        excitation=args.excitation,
        radius=args.radius,
        memory_horizon=horizon,
    )

    started = time.perf_counter()
    results = run(args.trials, args.seed, settings)
    elapsed = time.perf_counter() - started
    print(
        f"Goal-inference accuracy, Sec. 5.4.3 ({args.trials} trials, seed {args.seed}, "
        f"mean {results.mean_length:.0f} steps, {results.excluded:.1f} % of steps with u_h = 0 "
        f"excluded, {elapsed:.0f} s)"
    )
    print(f"| {'scheme':18} | accuracy % | dissertation % | difference pp |")
    print(f"|{'-' * 20}|------------|----------------|---------------|")
    for name, score in results.overall.items():
        paper = DISSERTATION["field-theoretic" if name == CLIPPED else name]
        print(
            f"| {name:18} | {score.percent:10.2f} | {paper:14.2f} | {score.percent - paper:+13.2f} |"
        )

    names = list(results.overall)
    print(f"\nPer number of goals\n| n_g | trials | {' | '.join(f'{n:18}' for n in names)} |")
    print(f"|-----|--------|{'|'.join('-' * 20 for _ in names)}|")
    for n_goals, scores in results.by_goals.items():
        cells = " | ".join(f"{scores[n].percent:18.2f}" for n in names)
        print(f"| {n_goals:3} | {results.trials_by_goals[n_goals]:6} | {cells} |")

    print("\nCost per update (dt = 1/60 s, median of 5 x 2000 updates)")
    print(f"| {'scheme':18} | 3 goals µs | 10 goals µs |")
    print(f"|{'-' * 20}|------------|-------------|")
    for name, make in schemes(settings).items():
        print(f"| {name:18} | {update_cost(make, 3):10.1f} | {update_cost(make, 10):11.1f} |")

    memory = results.overall["memory-based"].percent
    beaten = all(
        results.overall[n].percent > memory for n in ("recursive Bayes", "field-theoretic")
    )
    if not beaten:
        print("FAILED: recursive Bayes and field-theoretic must both beat memory-based")
    return 0 if beaten else 1


if __name__ == "__main__":
    raise SystemExit(main())
