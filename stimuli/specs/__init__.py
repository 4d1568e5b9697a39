"""Pydantic models of every ``stimulusType`` (the trial level of Experiment.json)."""
