"""A participant's trial order, computed once from a recorded seed with RemoteHRI's semantics."""

from __future__ import annotations

import random
from typing import TypedDict

from server.core.experiment_file import Experiment


class OrderedTrial(TypedDict):
    """One position of a participant's order, as stored with the session."""

    trial_id: str
    block_name: str | None


def build_order(
    experiment: Experiment, seed: int, condition: str | None = None
) -> list[OrderedTrial]:
    """The flattened trial order for ``seed``.

    preExperiment first in file order; then the blocks in file order, or shuffled as whole units
    when ``shuffleBlocks``; within each block its preTrials, then its trials (shuffled when
    ``shuffleTrials``), then its postTrials; then postExperiment. Blocks restricted to
    ``conditions`` are left out for sessions in other conditions. The same seed always gives
    the same order; shuffles are uniform (Fisher-Yates), so every permutation is reachable.
    """
    rng = random.Random(seed)
    model = experiment.model
    order: list[OrderedTrial] = [
        {"trial_id": f"preExperiment[{i}]", "block_name": None}
        for i in range(len(model.preExperiment))
    ]
    block_indices = [
        b
        for b, block in enumerate(model.blocks)
        if block.conditions is None or condition in block.conditions
    ]
    if model.shuffleBlocks:
        rng.shuffle(block_indices)
    for b in block_indices:
        block = model.blocks[b]
        trial_positions = list(range(len(block.trials)))
        if block.shuffleTrials:
            rng.shuffle(trial_positions)
        ids = [f"blocks[{b}].preTrials[{i}]" for i in range(len(block.preTrials))]
        ids += [f"blocks[{b}].trials[{i}]" for i in trial_positions]
        ids += [f"blocks[{b}].postTrials[{i}]" for i in range(len(block.postTrials))]
        order += [{"trial_id": trial_id, "block_name": block.blockName} for trial_id in ids]
    order += [
        {"trial_id": f"postExperiment[{i}]", "block_name": None}
        for i in range(len(model.postExperiment))
    ]
    return order
