"""Experiment.json loading: RemoteHRI's real files, legacy keys, coercion, errors with paths."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from server.core.experiment_file import ExperimentFileError, load_experiment, parse_experiment
from server.core.json_schema import experiment_json_schema
from tests.support import DEMO, REPO, remotehri_files


@pytest.mark.parametrize("path", remotehri_files(), ids=lambda p: p.name)
def test_every_remotehri_file_loads(path: Path) -> None:
    experiment = load_experiment(path)
    document = json.loads(path.read_text())
    expected = len(document.get("preExperiment", [])) + sum(
        len(b.get("preTrials", [])) + len(b["trials"]) + len(b.get("postTrials", []))
        for b in document["blocks"]
    )
    assert len(experiment.trials) == expected
    assert len(experiment.version) == 64


def test_cli_validates_every_remotehri_file() -> None:
    files = [str(p) for p in remotehri_files()]
    run = subprocess.run(
        [sys.executable, "-m", "server.cli", "validate", *files],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.count(": ok (") == len(files)


def test_legacy_robot_location_maps_to_human_agent_and_strings_are_coerced() -> None:
    old = next(p for p in remotehri_files() if p.name == "ExperimentOld.json")
    experiment = load_experiment(old)
    trial = experiment.trials["blocks[1].trials[0]"]
    served = trial.served_spec()
    # ExperimentOld.json writes "25", "20", "23" and robotLocationX/Y as strings.
    raw = trial.raw
    assert isinstance(raw["width"], str)
    assert served["width"] == int(raw["width"])
    assert served["humanAgent"]["x"] == int(raw["robotLocationX"])
    assert served["humanAgent"]["y"] == int(raw["robotLocationY"])
    assert served["robotLocationX"] == raw["robotLocationX"]  # the legacy key is passed on too


def test_unknown_keys_are_kept_and_passed_through() -> None:
    awt = next(p for p in remotehri_files() if p.name == "Experiment_ContDyn_awt.json")
    experiment = load_experiment(awt)
    served = experiment.trials["blocks[0].trials[0]"].served_spec()
    assert served["goal_img"] == "png/goal_icon_v4_fwrbwl.png"
    assert served["trial_type"] == "fwr"
    assert served["humanAgent"]["linearMu"] == 1
    assert experiment.model.blocks[0].model_extra == {"block_type": "train"}


BROKEN = {
    "shuffleBlocks": "maybe",
    "blocks": [
        {
            "blockName": "b",
            "trials": [
                {
                    "stimulusType": "grid-world",
                    "width": "five",
                    "height": 5,
                    "goalLocationX": 0,
                    "goalLocationY": 0,
                    "humanAgent": {"x": 0, "y": 0},
                },
                {"stimulusType": "gridworld"},
                {"stimulusType": "survey", "questions": [{"type": "select", "text": "?"}]},
                {"text": "no type"},
                {
                    "stimulusType": "grid-world",
                    "width": 3,
                    "height": 3,
                    "goalLocationX": 9,
                    "goalLocationY": 0,
                    "humanAgent": {"x": 0, "y": 0},
                },
            ],
        }
    ],
}


def test_a_broken_file_reports_every_problem_with_its_path(tmp_path: Path) -> None:
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(BROKEN))
    run = subprocess.run(
        [sys.executable, "-m", "server.cli", "validate", str(path)],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert run.returncode == 2
    lines = run.stdout.strip().splitlines()
    paths = [line.split(": ")[1] for line in lines]
    assert paths == [
        "shuffleBlocks",
        "blocks[0].trials[0].width",
        "blocks[0].trials[1].stimulusType",
        "blocks[0].trials[2].questions[0]",
        "blocks[0].trials[3].stimulusType",
        "blocks[0].trials[4]",
    ]
    assert all(line.startswith(f"{path}: ") for line in lines)
    assert "outside the 3 x 3 grid" in lines[-1]
    assert "unknown stimulus type 'gridworld'" in lines[2]


def test_invalid_json_names_line_and_column(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"blocks": [\n  {"trials": [}\n]}')
    with pytest.raises(ExperimentFileError) as caught:
        load_experiment(path)
    assert "line 2 column" in str(caught.value)


def test_a_broken_file_is_never_served(tmp_path: Path) -> None:
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(BROKEN))
    run = subprocess.run(
        [sys.executable, "-m", "server.cli", "serve", str(path), "--port", "1"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=60,
    )
    assert run.returncode == 2
    assert "blocks[0].trials[0].width" in run.stderr


def test_version_ignores_formatting_but_not_content() -> None:
    document = json.loads(DEMO.read_text())
    a = parse_experiment(document, "a")
    b = parse_experiment(json.loads(json.dumps(document, indent=7, sort_keys=True)), "b")
    document["blocks"][0]["shuffleTrials"] = not document["blocks"][0]["shuffleTrials"]
    c = parse_experiment(document, "c")
    assert a.version == b.version != c.version


def test_condition_of_a_block_must_be_declared() -> None:
    document = {
        "conditions": ["a"],
        "blocks": [
            {"conditions": ["b"], "trials": [{"stimulusType": "text-display", "text": "x"}]}
        ],
    }
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(document, "x")
    assert caught.value.problems == [
        ("blocks[0].conditions", "condition 'b' is not listed in 'conditions'")
    ]


def test_json_schema_covers_every_stimulus_type() -> None:
    from stimuli.registry import REGISTRY

    schema = experiment_json_schema()
    consts = {ref["$ref"].rsplit("/", 1)[1] for ref in schema["$defs"]["Trial"]["oneOf"]}
    assert consts == {entry.spec.__name__ for entry in REGISTRY.values()}
    assert schema["properties"]["blocks"]["items"]["$ref"] == "#/$defs/Block"
    run = subprocess.run(
        [sys.executable, "-m", "server.cli", "schema"], capture_output=True, text=True, cwd=REPO
    )
    assert json.loads(run.stdout)["title"] == "RemoteHRI Experiment.json"
    published = json.loads((REPO / "docs" / "experiment.schema.json").read_text())
    assert published == json.loads(run.stdout), (
        "regenerate: remotehri schema > docs/experiment.schema.json"
    )


OUR_EXPERIMENTS = sorted((REPO / "experiments").glob("*/Experiment.json"))


@pytest.mark.parametrize("path", OUR_EXPERIMENTS, ids=lambda p: p.parent.name)
def test_every_experiment_of_this_repository_loads(path: Path) -> None:
    experiment = load_experiment(path)
    assert experiment.slug == path.parent.name


def test_the_chapter_4_replica_has_the_studys_design() -> None:
    # Sec. 4.4.3: two blocks per assistance condition, six trials each, 50 s per trial, a
    # NASA-TLX after each block; Sec. 4.4.2: both calibration protocols first.
    path = REPO / "experiments" / "ch4-interface-aware" / "Experiment.json"
    document = json.loads(path.read_text())
    protocols = [t.get("protocol") for t in document["preExperiment"]]
    assert protocols[-2:] == ["internal-model", "input-distortion"]
    conditions: dict[str, int] = {}
    for block in document["blocks"]:
        kinds = {t["sharedControl"]["interface"]["assistance"] for t in block["trials"]}
        assert len(kinds) == 1 and len(block["trials"]) == 6
        assert all(t["timeLimit"] == 50 and t["initialMode"] is None for t in block["trials"])
        assert block["postTrials"][0]["questions"][0]["id"] == "tlx_mental"
        (kind,) = kinds
        conditions[kind] = conditions.get(kind, 0) + 1
    assert conditions == {"none": 2, "filtered": 2, "corrective": 2}
    # Driven by a sip-and-puff on a gamepad axis (or its keyboard stand-ins), checked first.
    kinds = [t["stimulusType"] for t in document["preExperiment"]]
    assert kinds.index("device-check") < kinds.index("interface-calibration")
    trials = [t for block in document["blocks"] for t in block["trials"]]
    assert all(t["input"]["device"] == "gamepad-pressure" for t in trials)
    load_experiment(path)


def test_the_chapter_7_replica_tunes_after_the_presets() -> None:
    path = REPO / "experiments" / "ch7-user-tuning" / "Experiment.json"
    presets, customisation = json.loads(path.read_text())["blocks"]
    arbitrations = [t["sharedControl"]["arbitration"] for t in presets["trials"]]
    assert [a["preset"] for a in arbitrations] == ["tel", "min", "mid", "max"]
    kinds = [t["stimulusType"] for t in customisation["trials"]]
    assert kinds == ["assistance-tuning", "robot-arm-6dof"] * 4
    assert all(
        t["sharedControl"]["arbitration"]["tuned"]
        for t in customisation["trials"]
        if t["stimulusType"] == "robot-arm-6dof"
    )


def test_the_chapter_5_replica_pairs_each_interface_with_both_paradigms() -> None:
    # Sec. 5.5: a 2-axis joystick and a head array, each under the Manual paradigm (three
    # trials) and the Disambiguation paradigm (five trials, with the request).
    path = REPO / "experiments" / "ch5-disambiguation" / "Experiment.json"
    blocks = json.loads(path.read_text())["blocks"]
    seen = set()
    for block in blocks:
        trials = block["trials"]
        interfaces = {t["interface"] for t in trials}
        requests = {"disambiguation" in t["sharedControl"] for t in trials}
        assert len(interfaces) == 1 and len(requests) == 1
        (interface,), (request,) = interfaces, requests
        assert len(trials) == (5 if request else 3)
        assert all(len(t["goals"]) == 5 and t["initialMode"] is None for t in trials)
        seen.add((interface, request))
    assert seen == {(i, r) for i in ("joystick-2axis", "head-array") for r in (False, True)}


def test_the_chapter_6_replica_takes_turns_in_both_conditions() -> None:
    # Sec. 6.7: calibration first, six blocks of eight trials, three or four goals, turn taking
    # in the Disambiguation and Control conditions, NASA-TLX after each block.
    path = REPO / "experiments" / "ch6-turn-taking" / "Experiment.json"
    document = json.loads(path.read_text())
    assert [t.get("protocol") for t in document["preExperiment"][-2:]] == [
        "internal-model",
        "input-distortion",
    ]
    conditions: dict[str, int] = {}
    for block in document["blocks"]:
        assert len(block["trials"]) == 8
        kinds = {t["sharedControl"]["turnTaking"]["condition"] for t in block["trials"]}
        assert len(kinds) == 1
        assert all(3 <= len(t["goals"]) <= 4 for t in block["trials"])
        (kind,) = kinds
        conditions[kind] = conditions.get(kind, 0) + 1
    assert conditions == {"disambiguation": 3, "control": 3}
