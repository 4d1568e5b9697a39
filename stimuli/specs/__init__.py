"""Pydantic models of every ``stimulusType`` (the trial level of Experiment.json)."""

# TEMPORARY (removed before this session ends): the registry moved to ``stimuli.registry``.


def __getattr__(name: str) -> object:
    if name in ("REGISTRY", "StimulusEntry"):
        import stimuli.registry

        return getattr(stimuli.registry, name)
    raise AttributeError(name)
