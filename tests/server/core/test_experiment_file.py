"""Experiment.json loading: RemoteHRI's real files, legacy keys, coercion, errors with paths."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from server.cli import main
from server.core.experiment_file import (
    ExperimentFileError,
    load_experiment,
    parse_experiment,
    parse_experiment_bytes,
    version_of,
)
from server.core.json_schema import experiment_json_schema
from server.core.json_text import MAX_BYTES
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
    # Experiment_ContDyn.json's second trial cannot be finished (test_finishability): reported
    # as an error, though the file loads and is served.
    assert run.returncode == 2, run.stdout + run.stderr
    assert run.stdout.count(": ok (") == len(files) - 1
    [error] = [line for line in run.stdout.splitlines() if ": ok (" not in line]
    assert "Experiment_ContDyn.json: blocks[0].trials[1].humanAgent.rotationMu:" in error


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
    stimulus_types = [t["stimulusType"] for t in document["preExperiment"]]
    assert stimulus_types.index("device-check") < stimulus_types.index("interface-calibration")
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


# Hostile files (issue 11): each is refused with the JSON path of the value (and its line and
# column), by `validate` with exit code 2 and by `serve`, never with a traceback.
TRIAL = '{"stimulusType": "text-display", "text": "x", "extra": @}'
HOSTILE_TEXT = '{"blocks": [{"trials": [' + TRIAL + "]}]}"
EXTRA = "blocks[0].trials[0].extra"
HOSTILE = {
    "huge-int": ("1" * 5000, EXTRA, "the integer 111111111111...111111 (5000 digits) is too large"),
    "deep": ("[" * 5000 + "]" * 5000, EXTRA + "[0]" * 59, "is nested deeper than 64 levels"),
    "surrogate": ('"a\\ud800"', EXTRA, "contains \\ud800 (character 2), half of a UTF-16"),
    "minus-infinity": ("-Infinity", EXTRA, "-Infinity is not JSON"),
    "infinity": ("Infinity", EXTRA, "Infinity is not JSON"),
    "nan": ("NaN", EXTRA, "NaN is not JSON"),
    "1e999": ("1e999", EXTRA, "the number 1e999 is too large"),
    "nul": ('"a\\u0000b"', EXTRA, "contains a NUL character (\\u0000)"),
    "nul-key": ('{"a\\u0000": 1}', EXTRA + '["a\\u0000"]', "the key contains a NUL character"),
}


def hostile_file(folder: Path, name: str) -> Path:
    path = folder / f"{name}.json"
    path.write_text(HOSTILE_TEXT.replace("@", HOSTILE[name][0]))
    return path


@pytest.mark.parametrize("name", HOSTILE)
def test_a_hostile_value_is_refused_with_its_path_line_and_column(
    tmp_path: Path, name: str
) -> None:
    _, path, message = HOSTILE[name]
    with pytest.raises(ExperimentFileError) as caught:
        load_experiment(hostile_file(tmp_path, name))
    ((where, what),) = caught.value.problems
    assert where == path
    assert what.startswith(message)
    # The line and column of the value; a container deeper than the limit is pointed at itself.
    shift = {"deep": 59, "nul-key": len('{"a\\u0000": ')}.get(name, 0)
    column = f"line 1, column {HOSTILE_TEXT.index('@') + 1 + shift}"
    assert what.endswith(f"({column})")


def test_slider_min_in_a_hostile_file_is_refused() -> None:
    # The attacker's example: Python's json reads -Infinity as a float for the slider's min.
    text = (
        '{"blocks": [{"trials": [{"stimulusType": "survey", "questions": '
        '[{"type": "slider", "text": "?", "min": -Infinity, "max": 1e999}]}]}]}'
    )
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment_bytes(text.encode(), "x")
    assert [p for p, _ in caught.value.problems] == [
        "blocks[0].trials[0].questions[0].min",
        "blocks[0].trials[0].questions[0].max",
    ]


DUPLICATED = """{"blocks": [{"trials": [
  {"stimulusType": "text-display", "text": "x",
   "stimulusType": "image", "src": "a.png", "meta": {"k": 1, "k": 2, "k": 3}}
]}]}"""


def test_duplicated_keys_are_refused_with_the_object_path_and_the_key() -> None:
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment_bytes(DUPLICATED.encode(), "x")
    assert caught.value.problems == [
        (
            "blocks[0].trials[0]",
            'the key "stimulusType" appears twice in this object (line 3, column 4)',
        ),
        (
            "blocks[0].trials[0].meta",
            'the key "k" appears 3 times in this object (line 3, column 62)',
        ),
    ]


def test_nesting_up_to_the_limit_is_accepted_and_one_more_level_is_not() -> None:
    def text(levels: int) -> bytes:
        # The top object, "blocks", the block, "trials" and the trial are five levels.
        inner = "[" * (levels - 5) + "]" * (levels - 5)
        return HOSTILE_TEXT.replace("@", inner).encode()

    parse_experiment_bytes(text(64), "x")
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment_bytes(text(65), "x")
    ((path, message),) = caught.value.problems
    assert path == EXTRA + "[0]" * 59 and message.startswith("is nested deeper than 64 levels")


def test_extreme_but_finite_numbers_are_accepted() -> None:
    values = ["1.7976931348623157e308", "-5e-324", "-0.0", "1e-999", str(2**1023), "-" + "9" * 308]
    for value in values:
        experiment = parse_experiment_bytes(HOSTILE_TEXT.replace("@", value).encode(), value)
        assert experiment.trials["blocks[0].trials[0]"].raw["extra"] == json.loads(value)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"", "the file is empty"),
        (b" \n\t ", "the file is empty"),
        (b"[]", "the top level must be a JSON object, not an array"),
        (b'"blocks"', "the top level must be a JSON object, not a string"),
        (b"null", "the top level must be a JSON object, not null"),
        (
            b'{"experimentName": "caf\xe9"}',
            "the file is not UTF-8 text: byte 0xE9 at line 1, column 24 (save it as UTF-8)",
        ),
        (
            '{"a": 1}'.encode("utf-16"),
            "the file is UTF-16 text (it starts with a UTF-16 byte order mark): save it as UTF-8",
        ),
        (
            '{"a": 1}'.encode("utf-32"),
            "the file is UTF-32 text (it starts with a UTF-32 byte order mark): save it as UTF-8",
        ),
        (
            '{"a": 1}'.encode("utf-16-le"),
            "the file holds a NUL byte at offset 1: it is not UTF-8 text (UTF-16?)",
        ),
        (b"\xef\xbb\xbf", "the file is empty"),
    ],
)
def test_files_that_are_not_json_objects_get_a_clear_error(data: bytes, message: str) -> None:
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment_bytes(data, "x")
    assert caught.value.problems == [("", message)]


def test_a_utf8_byte_order_mark_is_allowed() -> None:
    data = b"\xef\xbb\xbf" + HOSTILE_TEXT.replace("@", '"\\ud83d\\ude00 \u00e9"').encode()
    experiment = parse_experiment_bytes(data, "x")
    assert experiment.trials["blocks[0].trials[0]"].raw["extra"] == "\U0001f600 \u00e9"


def test_a_huge_file_is_refused_without_reading_it_whole(tmp_path: Path) -> None:
    path = tmp_path / "huge.json"
    with path.open("wb") as out:
        out.truncate(MAX_BYTES * 4)  # sparse: costs no disk, reads as NUL bytes
    with pytest.raises(ExperimentFileError) as caught:
        load_experiment(path)
    assert caught.value.problems == [("", "the file is larger than 16 MiB (16777216 bytes)")]
    with pytest.raises(ExperimentFileError) as caught:
        load_experiment(Path("/dev/zero"))
    assert caught.value.problems == [("", "the file is larger than 16 MiB (16777216 bytes)")]


def test_many_problems_are_listed_up_to_a_bound() -> None:
    trials = ",".join([TRIAL.replace("@", "NaN")] * 500)
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment_bytes(('{"blocks": [{"trials": [' + trials + "]}]}").encode(), "x")
    problems = caught.value.problems
    assert len(problems) == 101
    assert problems[99][0] == "blocks[0].trials[99].extra"
    assert problems[100] == ("", "more problems follow; only the first 100 are listed")


@pytest.mark.parametrize(
    ("value", "problem"),
    [
        (math.nan, "must be a finite number (NaN and Infinity are not JSON)"),
        (-math.inf, "must be a finite number (NaN and Infinity are not JSON)"),
        (10**5000, "the integer of about 5001 digits is too large"),
        ("\ud800", "contains \\ud800 (character 1)"),
        ("a\x00", "contains a NUL character"),
        ((1, 2), "is not a JSON value (a Python tuple)"),
    ],
    ids=["nan", "-inf", "huge-int", "surrogate", "nul", "tuple"],
)
def test_a_decoded_document_is_checked_as_strictly_as_text(value: object, problem: str) -> None:
    # Documents also come from the database (earlier versions) and from tests, not only text.
    trial = {"stimulusType": "text-display", "text": "x", "extra": value}
    document = {"blocks": [{"trials": [trial]}]}
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(document, "x")
    ((path, message),) = caught.value.problems
    assert path == EXTRA and message.startswith(problem)


def test_a_deeply_nested_document_is_refused_without_recursing_into_it() -> None:
    deep: list[object] = []
    for _ in range(100_000):
        deep = [deep]
    document = {"blocks": [{"trials": [{"stimulusType": "text-display", "extra": deep}]}]}
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(document, "x")
    assert caught.value.problems[0][1] == "is nested deeper than 64 levels"


@pytest.mark.parametrize(
    ("question", "problem"),
    [
        ({"min": "-Infinity"}, ("min", "must be a finite number, not '-Infinity'")),
        ({"max": "NaN"}, ("max", "must be a finite number, not 'NaN'")),
        ({"step": "1e999"}, ("step", "must be a finite number, not '1e999'")),
    ],
)
def test_numbers_written_as_strings_must_be_finite(
    question: dict[str, object], problem: tuple[str, str]
) -> None:
    document = {
        "blocks": [
            {"trials": [{"stimulusType": "survey", "questions": [{"type": "slider", **question}]}]}
        ]
    }
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(document, "x")
    assert caught.value.problems == [(f"blocks[0].trials[0].questions[0].{problem[0]}", problem[1])]


def test_a_slider_between_the_extremes_of_a_double_starts_in_the_middle() -> None:
    # floor((min + max) / 2) overflowed to infinity and raised OverflowError (a traceback).
    question = {"type": "slider", "text": "?", "min": -1.7e308, "max": -1.7e308}
    document = {"blocks": [{"trials": [{"stimulusType": "survey", "questions": [question]}]}]}
    served = parse_experiment(document, "x").trials["blocks[0].trials[0]"].served_spec()
    assert served["questions"][0]["initial"] == -1.7e308


def test_an_integer_written_as_a_string_must_fit_a_double() -> None:
    # The model reads "1" * 400 as an integer that no browser (nor a later world) holds.
    demo = json.loads(DEMO.read_text())
    trial = next(
        t for b in demo["blocks"] for t in b["trials"] if t["stimulusType"] == "continuous-world"
    )
    trial["gridApproximation"] = "1" * 400
    document = {"blocks": [{"trials": [trial]}]}
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(document, "x")
    assert [p for p, _ in caught.value.problems] == ["blocks[0].trials[0].gridApproximation"]


def test_validate_and_serve_refuse_hostile_files_with_the_same_messages(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    files = [hostile_file(tmp_path, name) for name in HOSTILE]
    odd_name = tmp_path / os.fsdecode(b"caf\xe9.json")  # not UTF-8: must still print
    odd_name.write_text(HOSTILE_TEXT.replace("@", "NaN"))
    files.append(odd_name)
    validate = subprocess.run(
        [sys.executable, "-m", "server.cli", "validate", *map(str, files)],
        capture_output=True,
        cwd=REPO,
    )
    assert validate.returncode == 2, validate.stderr
    assert validate.stderr == b""
    lines = validate.stdout.decode().splitlines()
    assert len(lines) == len(files)
    # In this process: `serve` refuses before it imports or binds anything more.
    assert main(["serve", *map(str, files), "--port", "1"]) == 2
    refused = capsys.readouterr().err.splitlines()
    assert refused[0] == "Not serving: the experiments have problems."
    assert refused[1:] == lines
    for name, line in zip(HOSTILE, lines, strict=False):
        _, path, message = HOSTILE[name]
        assert line.startswith(f"{tmp_path / name}.json: {path}: {message}")
    assert lines[-1].startswith(f"{tmp_path}/caf\\udce9.json: {EXTRA}: NaN is not JSON")


def test_a_bad_legacy_key_is_reported_where_the_file_has_it() -> None:
    # robotLocationX/Y fill humanAgent: "humanAgent.x" is not a path of the file.
    trial = {"stimulusType": "grid-world", "width": 5, "height": 5, "goalLocationX": 0}
    trial |= {"goalLocationY": 0, "robotLocationX": "left", "robotLocationY": 1}
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment({"blocks": [{"trials": [trial]}]}, "x")
    assert [p for p, _ in caught.value.problems] == ["blocks[0].trials[0].robotLocationX"]


def test_odd_keys_are_quoted_in_paths() -> None:
    path = REPO / "experiments" / "ch6-turn-taking" / "Experiment.json"
    document = json.loads(path.read_text())
    document["blocks"][0]["trials"][0]["sharedControl"][""] = 1
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment(document, "x")
    assert caught.value.problems == [('blocks[0].trials[0].sharedControl[""]', "unknown key")]


def test_a_folder_with_hostile_files_is_refused_file_by_file(tmp_path: Path) -> None:
    # Looking for experiments in a folder decoded every *.json with Python's json: a deep or
    # huge-integer file raised RecursionError or ValueError there, before any message.
    from server.services.catalog import load_all

    for name in ("deep", "huge-int", "nan"):
        hostile_file(tmp_path, name)
    (tmp_path / "big.json").write_bytes(b" " * (MAX_BYTES + 1))
    with pytest.raises(ExperimentFileError) as caught:
        load_all([tmp_path])
    assert [p.split(": ")[0] for p, _ in caught.value.problems] == [
        str(tmp_path / f"{name}.json") for name in ("big", "deep", "huge-int", "nan")
    ]


def test_a_stored_version_accepted_before_the_strict_loader_still_loads(tmp_path: Path) -> None:
    # SQLite stores NaN; a version served before NaN was refused must still resume and export.
    from server.core.db import Database
    from server.persistence.models import ExperimentVersion
    from server.persistence.schema import upgrade
    from server.services.catalog import Catalog

    old = {"blocks": [{"trials": [{"stimulusType": "text-display", "text": "x", "k": math.nan}]}]}
    database = Database(f"sqlite:///{tmp_path / 'old.sqlite3'}")
    upgrade(database)
    with database.transaction() as db:
        db.add(
            ExperimentVersion(
                version=version_of(old), slug="old", name="old", document=old, source_path=None
            )
        )
    catalog = Catalog(database, [load_experiment(DEMO)])
    with database.reader() as db:
        experiment = catalog.version(db, version_of(old))
    assert experiment.version == version_of(old)
    assert list(experiment.trials) == ["blocks[0].trials[0]"]
