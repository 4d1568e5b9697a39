"""Warnings of `remotehri validate` (issue 13): misspelt keys, flags written as strings, --strict."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from server.cli import main
from server.core.experiment_file import ExperimentFileError, load_experiment, parse_experiment
from server.core.lint import suggestion
from tests.support import REPO, remotehri_files


def grid_trial(**extra: Any) -> dict[str, Any]:
    trial: dict[str, Any] = {"stimulusType": "grid-world", "width": 5, "height": 5}
    trial |= {"goalLocationX": 0, "goalLocationY": 0, "humanAgent": {"x": 1, "y": 1}}
    return trial | extra


def document(**top: Any) -> dict[str, Any]:
    block = {"blockName": "b", "shuffleTrials": False, "trials": [grid_trial()]}
    return {"shuffleBlocks": False, "blocks": [block]} | top


def warnings_of(doc: dict[str, Any]) -> dict[str, str]:
    return dict(parse_experiment(doc, "x").warnings)


def test_a_misspelt_top_level_key_is_a_warning_with_a_suggestion() -> None:
    doc = document()
    doc["shuffleBlock"] = doc.pop("shuffleBlocks")
    experiment = parse_experiment(doc, "x")
    assert experiment.warnings == [
        ("shuffleBlock", "unknown key, kept but not read: did you mean 'shuffleBlocks'?")
    ]
    assert experiment.document["shuffleBlock"] is False  # kept, as RemoteHRI keeps it


def test_a_misspelt_block_key_is_a_warning_with_its_path() -> None:
    doc = document()
    doc["blocks"][0]["shuffletrials"] = doc["blocks"][0].pop("shuffleTrials")
    assert warnings_of(doc) == {
        "blocks[0].shuffletrials": "unknown key, kept but not read: did you mean 'shuffleTrials'?"
    }


def test_a_misspelt_trial_key_is_checked_against_its_stimulus_types_keys() -> None:
    doc = document()
    doc["blocks"][0]["trials"] = [
        {"stimulusType": "text-display", "text": "x"},
        {"stimulusType": "text-display", "text": "x"},
        grid_trial(goalLocationx=3, tickTme=100, visualiseGridLines=False),
    ]
    warnings = warnings_of(doc)
    assert warnings == {
        "blocks[0].trials[2].goalLocationx": "unknown key, kept but not read: did you mean "
        "'goalLocationX'? (the object also has 'goalLocationX')",
        "blocks[0].trials[2].tickTme": "unknown key, kept but not read: did you mean 'tickTime'?",
        "blocks[0].trials[2].visualiseGridLines": "unknown key, kept but not read: did you mean "
        "'visualizeGridLines'?",
    }


def test_a_misspelt_required_key_explains_the_error_it_causes() -> None:
    trial = grid_trial()
    trial["goalLocationx"] = trial.pop("goalLocationX")
    doc = document()
    doc["blocks"][0]["trials"] = [trial]
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(doc, "x")
    assert caught.value.problems == [("blocks[0].trials[0].goalLocationX", "is missing (required)")]
    assert [p for p, _ in caught.value.warnings] == ["blocks[0].trials[0].goalLocationx"]


@pytest.mark.parametrize(
    ("key", "known", "expected"),
    [
        ("robotLocationx", ["robotLocationX", "humanAgent"], "robotLocationX"),  # a legacy key
        ("goal_location_x", ["goalLocationX"], "goalLocationX"),
        ("widht", ["width", "height"], "width"),
        ("titel", ["title", "text"], "title"),
        ("trial_type", ["stimulusType", "title"], None),
        ("goal_img", ["goalHeight", "goalWidth"], None),
        ("block_type", ["blockName", "trials"], None),
        ("blockType", ["blockName"], None),
        ("questionnaire", ["questions"], None),
        ("x", ["y"], None),
    ],
)
def test_suggestions_are_for_near_misses_only(
    key: str, known: list[str], expected: str | None
) -> None:
    assert suggestion(key, known) == expected


def test_legacy_and_alias_keys_of_a_spec_are_known() -> None:
    trial = grid_trial(robotLocationx=1)
    del trial["humanAgent"]
    trial |= {"robotLocationX": 1, "robotLocationY": 1}
    image = {"stimulusType": "image", "imageLink": "a.png", "imageLinc": "b.png"}
    doc = document()
    doc["blocks"][0]["trials"] = [trial, image]
    assert warnings_of(doc) == {
        "blocks[0].trials[0].robotLocationx": "unknown key, kept but not read: did you mean "
        "'robotLocationX'? (the object also has 'robotLocationX')",
        "blocks[0].trials[1].imageLinc": "unknown key, kept but not read: did you mean "
        "'imageLink'? (the object also has 'imageLink')",
    }


@pytest.mark.parametrize("value", ["false", "no", "No", "0", "off"])
def test_a_flag_written_false_as_a_string_is_an_error(value: str) -> None:
    # RemoteHRI reads any non-empty string as true: "no" would shuffle there.
    doc = document(shuffleBlocks=value)
    doc["blocks"][0]["shuffleTrials"] = value
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(doc, "x")
    message = (
        f"is the string {value!r}, not a boolean: RemoteHRI reads any non-empty string as true "
        f"(so {value!r} would mean true); write true or false"
    )
    assert caught.value.problems == [
        ("shuffleBlocks", message),
        ("blocks[0].shuffleTrials", message),
    ]


@pytest.mark.parametrize("value", ["maybe", ""])
def test_a_flag_written_as_another_string_is_an_error(value: str) -> None:
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(document(shuffleBlocks=value), "x")
    assert caught.value.problems == [
        ("shuffleBlocks", f"is the string {value!r}, not a boolean; write true or false")
    ]


@pytest.mark.parametrize("value", ["true", "yes", "1"])
def test_a_flag_written_true_as_a_string_is_a_warning(value: str) -> None:
    doc = document(shuffleBlocks=value)
    doc["blocks"][0]["shuffleTrials"] = value
    experiment = parse_experiment(doc, "x")
    assert experiment.model.shuffleBlocks is True and experiment.model.blocks[0].shuffleTrials
    message = (
        f"is the string {value!r}, not a boolean (read as true, as RemoteHRI reads any "
        "non-empty string); write true or false"
    )
    assert experiment.warnings == [("shuffleBlocks", message), ("blocks[0].shuffleTrials", message)]


def test_a_trial_flag_written_as_a_string_is_a_warning() -> None:
    doc = document()
    doc["blocks"][0]["trials"] = [grid_trial(visualizeGridLines="false")]
    experiment = parse_experiment(doc, "x")
    assert experiment.trials["blocks[0].trials[0]"].served_spec()["visualizeGridLines"] is False
    assert experiment.warnings == [
        (
            "blocks[0].trials[0].visualizeGridLines",
            "is the string 'false', not a boolean: read here as false, but RemoteHRI reads any "
            "non-empty string as true; write true or false",
        )
    ]


def test_a_stored_version_keeps_its_string_flags() -> None:
    # A version served before string flags were refused still resumes, read as it was then.
    experiment = parse_experiment(document(shuffleBlocks="no"), "x", stored=True)
    assert experiment.model.shuffleBlocks is False and experiment.warnings == []


def write(tmp_path: Path, doc: dict[str, Any], name: str = "typo.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def test_validate_prints_warnings_and_exits_0_or_2_with_strict(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = document(shuffleBlock=True)
    doc["blocks"][0]["trials"][0]["goalLocationx"] = 1
    path = write(tmp_path, doc)
    warnings = [
        f"{path}: shuffleBlock: warning: unknown key, kept but not read: did you mean "
        "'shuffleBlocks'? (the object also has 'shuffleBlocks')",
        f"{path}: blocks[0].trials[0].goalLocationx: warning: unknown key, kept but not read: "
        "did you mean 'goalLocationX'? (the object also has 'goalLocationX')",
    ]
    assert main(["validate", str(path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[:2] == warnings and lines[2].startswith(f"{path}: ok (")
    assert main(["validate", "--quiet", str(path)]) == 0
    assert capsys.readouterr().out.splitlines() == warnings
    assert main(["validate", "--strict", str(path)]) == 2
    assert capsys.readouterr().out.splitlines() == [w.replace("warning: ", "") for w in warnings]


def test_strict_exit_code_from_the_command_line(tmp_path: Path) -> None:
    clean = write(tmp_path, document(), "clean.json")
    typo = write(tmp_path, document(shuffleBlock=True))

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        command = [sys.executable, "-m", "server.cli", "validate", *args]
        return subprocess.run(command, capture_output=True, text=True, cwd=REPO)

    assert run(str(clean), str(typo)).returncode == 0
    assert run("--strict", str(clean)).returncode == 0
    strict = run("--strict", str(clean), str(typo))
    assert strict.returncode == 2
    assert strict.stdout.splitlines()[0].startswith(f"{clean}: ok (")
    assert f"{typo}: shuffleBlock: unknown key" in strict.stdout
    assert f"{typo}: ok" not in strict.stdout


def test_errors_come_first_then_the_warnings_of_a_broken_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path, document(shuffleBlocks="no", shuffleBlock=True))
    assert main(["validate", str(path)]) == 2
    assert capsys.readouterr().out.splitlines() == [
        f"{path}: shuffleBlocks: is the string 'no', not a boolean: RemoteHRI reads any "
        "non-empty string as true (so 'no' would mean true); write true or false",
        f"{path}: shuffleBlock: warning: unknown key, kept but not read: did you mean "
        "'shuffleBlocks'? (the object also has 'shuffleBlocks')",
    ]


@pytest.mark.parametrize("path", remotehri_files(), ids=lambda p: p.name)
def test_remotehri_files_get_no_warnings(path: Path) -> None:
    # Their own keys (block_type, goal_img, trial_type, blockType...) are far from every known
    # key; --strict accepts them.
    assert load_experiment(path).warnings == []
    # Experiment_ContDyn.json's second trial cannot be finished (test_finishability): an error.
    unfinishable = path.name == "Experiment_ContDyn.json"
    assert main(["validate", "--strict", "--quiet", str(path)]) == (2 if unfinishable else 0)


def test_serve_refuses_a_flag_written_no(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path, document(shuffleBlocks="no"))
    assert main(["serve", str(path), "--port", "1"]) == 2
    assert (
        capsys.readouterr()
        .err.splitlines()[1]
        .startswith(f"{path}: shuffleBlocks: is the string 'no', not a boolean")
    )


def test_serve_prints_the_warnings_of_what_it_serves(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from server.cli import _load

    doc = document()
    doc["shuffleBlock"] = doc.pop("shuffleBlocks")
    path = write(tmp_path, doc)
    assert _load([str(path)]) is not None  # served all the same
    err = capsys.readouterr().err
    assert f"{path}: shuffleBlock: warning: unknown key" in err
    assert "did you mean 'shuffleBlocks'?" in err


def test_misspelt_keys_in_nested_objects_are_warnings_with_their_full_path() -> None:
    questions = [{"type": "text", "text": "?"}, {"type": "slider", "text": "?", "minn": 0}]
    survey = {"stimulusType": "survey", "questions": questions}
    trial = grid_trial(humanAgent={"x": 1, "y": 1, "angel": 0})
    trial["obstacles"] = [{"locationX": 3, "locationY": 3, "deltax": 1}]
    doc = document()
    doc["blocks"][0]["trials"] = [survey, trial]
    assert warnings_of(doc) == {
        "blocks[0].trials[0].questions[1].minn": "unknown key, kept but not read: did you mean "
        "'min'?",
        "blocks[0].trials[1].humanAgent.angel": "unknown key, kept but not read: did you mean "
        "'angle'?",
        "blocks[0].trials[1].obstacles[0].deltax": "unknown key, kept but not read: did you mean "
        "'deltaX'?",
    }


def test_a_misspelt_key_of_a_part_that_refuses_unknown_keys_gets_a_suggestion() -> None:
    source = json.loads((REPO / "experiments/ch4-interface-aware/Experiment.json").read_text())
    trial = next(
        t for b in source["blocks"] for t in b["trials"] if isinstance(t.get("sharedControl"), dict)
    )
    trial["sharedControl"]["arbitraton"] = {}
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment({"blocks": [{"trials": [trial]}]}, "x")
    assert caught.value.problems == [
        ("blocks[0].trials[0].sharedControl.arbitraton", "unknown key: did you mean 'arbitration'?")
    ]


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("continueWith", "mouse", "must be one of 'button', 'anyKey', not 'mouse'"),
        ("width", -5, "must be greater than 0, not -5"),
        ("width", 1000, "must be less than or equal to 200, not 1000"),
        ("tickTime", [1], "must be a valid number, not an array"),
        ("visualizeGridLines", None, "must be a valid boolean, not null"),
    ],
)
def test_an_error_names_the_value_given_and_what_is_allowed(
    key: str, value: Any, message: str
) -> None:
    doc = document()
    doc["blocks"][0]["trials"] = [grid_trial(**{key: value})]
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(doc, "x")
    assert (f"blocks[0].trials[0].{key}", message) in caught.value.problems


def test_an_unknown_question_type_names_the_types_there_are() -> None:
    doc = document()
    doc["blocks"][0]["trials"] = [
        {"stimulusType": "survey", "questions": [{"type": "hologram", "text": "?"}]}
    ]
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(doc, "x")
    [(path, message)] = caught.value.problems
    assert path == "blocks[0].trials[0].questions[0].type"
    assert message.startswith("must be one of 'text', 'textarea', 'number', 'slider'")
    assert message.endswith(", not 'hologram'")
