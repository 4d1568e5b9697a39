"""Table 7.1 (Sec. 7.2.4): what the verbal cues do to theta and alpha, as printed and corrected.

    .venv/bin/python benchmarks/reproduce_ch7_tuning.py [--starts 1000] [--seed 0]

``stimuli.shared_control.arbitration.tuning.Tuner`` maps a cue ("More", "Less", "Little
More", "Little Less") to a change of theta = (theta1, theta2, theta3) of alpha_theta(c)
(eq. 7.5, fig. 7.1). Its default table is Table 7.1 exactly as printed (``table="printed"``,
a trial's ``"tuningTable": "printed"``); ``table="corrected"`` (``"tuningTable":
"corrected"``) changes three printed cells, theta1 of "Less" and "Little More" (which move
alpha against the cue) and of "Little Less" ("no change", for symmetry; see the module
docstring of ``tuning``). Printed:

1. both tables, cell by cell, the differing cells marked;
2. each cue applied once at the ``mid`` preset (0.4, 0.7, 0.5): theta after it and the change
   of alpha_theta(c) over c in [0, 1] (201 points): its minimum, maximum and mean, and whether
   alpha moved with the cue for every c;
3. over ``--starts`` random valid theta (theta1 <= theta2 uniform, theta3 uniform; seeded):
   the share of starts where the cue moves alpha against its direction for some c;
4. a few cue sequences from ``mid`` with both tables (the final theta and the mean alpha).

The dissertation gives no measured numbers for the table (its effect is the participants'
custom levels of Sec. 7.3, not reproducible without them), so there is nothing to compare
against; checks (exit 1 if one fails): the printed table is the text's twelve cells, the two
tables differ in exactly three, and every corrected cue moves alpha with the cue for every c
from every start.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from stimuli.shared_control.arbitration.blending import alpha_theta  # noqa: E402
from stimuli.shared_control.arbitration.tuning import (  # noqa: E402
    MID,
    TABLES,
    Cue,
    TableName,
    Theta,
    Tuner,
)
from stimuli.shared_control.inference.base import FloatArray  # noqa: E402

#: Table 7.1 as the dissertation prints it: (theta1, theta2, theta3), 0 for "(no change)".
PRINTED_TEXT = {
    Cue.MORE: (-1, -1, 1),
    Cue.LESS: (-1, 1, -1),
    Cue.LITTLE_MORE: (1, -1, 1),
    Cue.LITTLE_LESS: (0, 1, -1),
}
LABELS = {
    Cue.MORE: "More",
    Cue.LESS: "Less",
    Cue.LITTLE_MORE: "Little More",
    Cue.LITTLE_LESS: "Little Less",
}
VARIANTS: tuple[TableName, ...] = ("printed", "corrected")
GRID = np.linspace(0.0, 1.0, 201)
SEQUENCES = (
    (Cue.MORE, Cue.LESS),
    (Cue.LESS, Cue.LESS, Cue.LITTLE_MORE),
    (Cue.MORE, Cue.MORE, Cue.LITTLE_LESS),
    (Cue.LESS, Cue.LITTLE_LESS, Cue.LITTLE_LESS),
)
_TOLERANCE = 1e-12


def alphas(theta: Theta) -> FloatArray:
    """alpha_theta(c) on the grid of c."""
    return np.array([alpha_theta(float(c), theta) for c in GRID])


def arrow(sign: int) -> str:
    return {1: "up", -1: "down", 0: "no change"}[sign]


def against(cue: Cue, before: FloatArray, after: FloatArray) -> bool:
    """Whether alpha moved against the cue's direction for some confidence c."""
    change = (after - before) * cue.direction
    return bool(np.any(change < -_TOLERANCE))


def random_starts(count: int, seed: int) -> list[Theta]:
    rng = np.random.default_rng(seed)
    starts = []
    for _ in range(count):
        lo, hi = np.sort(rng.uniform(size=2))
        starts.append(Theta(float(lo), float(hi), float(rng.uniform())))
    return starts


def against_share(table: TableName, cue: Cue, starts: list[Theta]) -> float:
    """% of ``starts`` from which one ``cue`` moves alpha against its direction somewhere."""
    hits = sum(
        against(cue, alphas(start), alphas(Tuner(theta=start, table=table).apply(cue).theta))
        for start in starts
    )
    return 100.0 * hits / len(starts)


def theta_text(theta: Theta) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in theta.as_tuple()) + ")"


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--starts", type=int, default=1000, help="random starting theta")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    failures: list[str] = []

    print("Table 7.1: the change of (theta1, theta2, theta3) per cue (* differs from printed)")
    print("| cue         | printed (default)        | corrected                   |")
    print("|-------------|--------------------------|-----------------------------|")
    differing = 0
    for cue in Cue:
        printed, fixed = TABLES["printed"][cue], TABLES["corrected"][cue]
        cells = []
        for p, c in zip(printed, fixed, strict=True):
            differing += p != c
            cells.append(arrow(c) + ("*" if p != c else ""))
        print(
            f"| {LABELS[cue]:11} | {', '.join(arrow(s) for s in printed):24} | "
            f"{', '.join(cells):27} |"
        )

    base = alphas(MID)
    print(
        f"\nOne cue at mid {theta_text(MID)}, delta-theta 0.1 (0.05 for the Little cues): "
        "theta after it and alpha_theta(c) after minus before, over c in [0, 1]"
    )
    print(
        "| table     | cue         | theta after           | min d-alpha | max d-alpha | "
        "mean d-alpha | with the cue for every c |"
    )
    print(
        "|-----------|-------------|-----------------------|-------------|-------------|"
        "--------------|--------------------------|"
    )
    for table in VARIANTS:
        for cue in Cue:
            theta = Tuner(theta=MID, table=table).apply(cue).theta
            change = alphas(theta) - base
            agrees = "no" if against(cue, base, alphas(theta)) else "yes"
            print(
                f"| {table:9} | {LABELS[cue]:11} | {theta_text(theta):21} | "
                f"{change.min():+11.3f} | {change.max():+11.3f} | {change.mean():+12.4f} | "
                f"{agrees:24} |"
            )

    starts = random_starts(args.starts, args.seed)
    print(
        f"\nShare of {args.starts} random starting theta (seed {args.seed}) where one cue "
        "moves alpha against the cue for some c (%)"
    )
    print("| table     | " + " | ".join(f"{LABELS[c]:11}" for c in Cue) + " |")
    print("|-----------|" + "|".join("-" * 13 for _ in Cue) + "|")
    shares: dict[TableName, list[float]] = {}
    for table in VARIANTS:
        shares[table] = [against_share(table, cue, starts) for cue in Cue]
        print(f"| {table:9} | " + " | ".join(f"{v:11.1f}" for v in shares[table]) + " |")

    print(
        "\nCue sequences from mid: final theta and mean alpha_theta(c) over c (mid: "
        f"{base.mean():.4f})"
    )
    print(
        "| cues                           | printed theta         | mean alpha | "
        "corrected theta       | mean alpha |"
    )
    print(
        "|--------------------------------|-----------------------|------------|"
        "-----------------------|------------|"
    )
    for sequence in SEQUENCES:
        cells = []
        for table in VARIANTS:
            tuner = Tuner(theta=MID, table=table)
            for cue in sequence:
                tuner = tuner.apply(cue)
            cells.append(f"{theta_text(tuner.theta):21} | {alphas(tuner.theta).mean():10.4f}")
        names = ", ".join(LABELS[c] for c in sequence)
        print(f"| {names:30} | " + " | ".join(cells) + " |")

    print()
    ok = TABLES["printed"] == PRINTED_TEXT
    print(f"  [{'ok' if ok else 'FAIL'}] the default table is Table 7.1's twelve cells as printed")
    if not ok:
        failures.append("printed table")
    ok = differing == 3
    print(f"  [{'ok' if ok else 'FAIL'}] the corrected table differs in {differing} cells (3)")
    if not ok:
        failures.append("three cells")
    ok = not any(shares["corrected"])
    print(f"  [{'ok' if ok else 'FAIL'}] every corrected cue moves alpha with the cue, all c")
    if not ok:
        failures.append("corrected monotone")
    if failures:
        print(f"\n{len(failures)} check(s) failed")
        return 1
    print("\nall checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
