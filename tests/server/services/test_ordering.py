"""Trial order: RemoteHRI's flattening and shuffling semantics, seeded."""

from __future__ import annotations

import math
from itertools import pairwise

from server.core.experiment_file import Experiment, load_experiment, parse_experiment
from server.services.ordering import build_order
from tests.support import remotehri_files


def _text(label: str) -> dict[str, str]:
    return {"stimulusType": "text-display", "text": label}


def _experiment(shuffle_blocks: bool = True, shuffle_trials: bool = True) -> Experiment:
    return parse_experiment(
        {
            "shuffleBlocks": shuffle_blocks,
            "preExperiment": [_text("pre0"), _text("pre1")],
            "blocks": [
                {
                    "blockName": "A",
                    "shuffleTrials": shuffle_trials,
                    "preTrials": [_text("Apre")],
                    "trials": [_text("A0"), _text("A1"), _text("A2")],
                    "postTrials": [_text("Apost")],
                },
                {"blockName": "B", "shuffleTrials": False, "trials": [_text("B0"), _text("B1")]},
                {
                    "blockName": "C",
                    "shuffleTrials": shuffle_trials,
                    "trials": [_text("C0"), _text("C1")],
                    "postTrials": [_text("Cpost0"), _text("Cpost1")],
                },
            ],
            "postExperiment": [_text("end")],
        },
        "test",
    )


def _labels(experiment: Experiment, seed: int) -> list[str]:
    return [experiment.trials[t["trial_id"]].raw["text"] for t in build_order(experiment, seed)]


def test_without_shuffles_the_order_is_the_file_order() -> None:
    experiment = _experiment(False, False)
    assert _labels(experiment, 1) == [
        "pre0",
        "pre1",
        "Apre",
        "A0",
        "A1",
        "A2",
        "Apost",
        "B0",
        "B1",
        "C0",
        "C1",
        "Cpost0",
        "Cpost1",
        "end",
    ]
    order = build_order(experiment, 1)
    assert [t["block_name"] for t in order[:4]] == [None, None, "A", "A"]
    assert order[0]["trial_id"] == "preExperiment[0]"
    assert order[3]["trial_id"] == "blocks[0].trials[0]"


def test_same_seed_same_order_and_seeds_differ() -> None:
    experiment = _experiment()
    assert _labels(experiment, 42) == _labels(experiment, 42)
    assert len({tuple(_labels(experiment, s)) for s in range(50)}) > 10


def test_pre_post_fixed_and_blocks_move_as_units() -> None:
    experiment = _experiment()
    for seed in range(300):
        labels = _labels(experiment, seed)
        assert labels[:2] == ["pre0", "pre1"] and labels[-1] == "end"
        body = labels[2:-1]
        blocks: list[str] = []
        for label in body:
            if not blocks or blocks[-1][0] != label[0]:
                blocks.append(label[0])
        assert sorted(blocks) == ["A", "B", "C"], body  # each block contiguous, once
        a = [x for x in body if x.startswith("A")]
        assert a[0] == "Apre" and a[-1] == "Apost"
        assert [x for x in body if x.startswith("B")] == ["B0", "B1"]  # unshuffled block
        c = [x for x in body if x.startswith("C")]
        assert c[-2:] == ["Cpost0", "Cpost1"]


def test_every_permutation_is_reachable_and_roughly_uniform() -> None:
    experiment = _experiment()
    block_orders: dict[tuple[str, ...], int] = {}
    trial_orders: dict[tuple[str, ...], int] = {}
    runs = 3000
    for seed in range(runs):
        labels = _labels(experiment, seed)
        blocks = tuple(dict.fromkeys(x[0] for x in labels[2:-1]))
        block_orders[blocks] = block_orders.get(blocks, 0) + 1
        trials = tuple(x for x in labels if x in ("A0", "A1", "A2"))
        trial_orders[trials] = trial_orders.get(trials, 0) + 1
    assert len(block_orders) == math.factorial(3)
    assert len(trial_orders) == math.factorial(3)
    for counts in (block_orders, trial_orders):
        # each of 6 permutations expected 500 times; 5 sigma is about +-100
        assert all(380 < c < 620 for c in counts.values()), counts


def test_conditions_select_blocks() -> None:
    experiment = parse_experiment(
        {
            "conditions": ["assist", "manual"],
            "blocks": [
                {"blockName": "intro", "trials": [_text("i")]},
                {"blockName": "assisted", "conditions": ["assist"], "trials": [_text("a")]},
                {"blockName": "manual", "conditions": ["manual"], "trials": [_text("m")]},
            ],
        },
        "x",
    )
    assert [t["block_name"] for t in build_order(experiment, 0, "assist")] == ["intro", "assisted"]
    assert [t["block_name"] for t in build_order(experiment, 0, "manual")] == ["intro", "manual"]


def test_remotehri_files_flatten_to_every_trial_once() -> None:
    for path in remotehri_files():
        experiment = load_experiment(path)
        order = build_order(experiment, 7)
        assert sorted(t["trial_id"] for t in order) == sorted(experiment.trials)
        for a, b in pairwise(order):
            assert a["trial_id"] != b["trial_id"]
