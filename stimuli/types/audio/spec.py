"""The ``audio`` spec: a recording, then its questions."""

from __future__ import annotations

from typing import Literal

from stimuli.specs.passive import MediaSpec


class AudioSpec(MediaSpec):
    """``audio``: a recording, then its questions."""

    stimulusType: Literal["audio"] = "audio"
