"""The published JSON Schema of Experiment.json: the top level plus one schema per stimulusType."""

from __future__ import annotations

from typing import Any

from server.core.experiment_file import ExperimentFile
from stimuli.registry import REGISTRY


def experiment_json_schema() -> dict[str, Any]:
    """JSON Schema (2020-12) whose trials are a ``oneOf`` keyed on ``stimulusType``."""
    schema = ExperimentFile.model_json_schema(ref_template="#/$defs/{model}")
    defs: dict[str, Any] = schema.setdefault("$defs", {})
    refs = []
    for kind, entry in REGISTRY.items():
        trial_schema = entry.spec.model_json_schema(ref_template="#/$defs/{model}")
        defs.update(trial_schema.pop("$defs", {}))
        name = entry.spec.__name__
        trial_schema["properties"]["stimulusType"] = {"const": kind}
        trial_schema.setdefault("required", [])
        if "stimulusType" not in trial_schema["required"]:
            trial_schema["required"].append("stimulusType")
        defs[name] = trial_schema
        refs.append({"$ref": f"#/$defs/{name}"})
    defs["Trial"] = {"oneOf": refs, "discriminator": {"propertyName": "stimulusType"}}
    trial_list = {"type": "array", "items": {"$ref": "#/$defs/Trial"}}
    for key in ("preExperiment", "postExperiment"):
        schema["properties"][key] = {**schema["properties"][key], **trial_list}
    for key in ("preTrials", "trials", "postTrials"):
        defs["Block"]["properties"][key] = {**defs["Block"]["properties"][key], **trial_list}
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "RemoteHRI Experiment.json"
    return schema
