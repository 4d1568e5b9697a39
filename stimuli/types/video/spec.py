"""The ``video`` spec: a video with optional WebVTT captions, then its questions."""

from __future__ import annotations

import re
from typing import Literal

from pydantic import Field, field_validator

from stimuli.specs.passive import MediaSpec

_VTT_PATH = re.compile(r"^[^?#]*\.vtt(?:[?#].*)?$", re.IGNORECASE)


class VideoSpec(MediaSpec):
    """``video``: a video, then its questions (RemoteHRI's ``videoLink`` is accepted).

    ``captions`` names a WebVTT file like ``src`` names the video (relative to the experiment's
    folder, e.g. ``media/robot.vtt``, served from it as ``text/vtt``; or an absolute address);
    the client shows it as the video's default ``<track kind="captions">``.
    """

    stimulusType: Literal["video"] = "video"
    captions: str | None = Field(
        default=None,
        description="A WebVTT (.vtt) captions file, relative to the experiment's folder like "
        "'src' (e.g. 'media/robot.vtt'); shown as the video's default captions track.",
    )
    captionsLanguage: str = Field(
        default="en",
        pattern=r"^[A-Za-z]{2,8}(-[A-Za-z0-9]{1,8})*$",
        description="BCP 47 language tag of the captions (the track's srclang).",
    )
    captionsLabel: str = Field(
        default="Captions", min_length=1, description="The captions track's name in the player."
    )

    @field_validator("captions")
    @classmethod
    def _captions(cls, value: str | None) -> str | None:
        if value is None:
            return None
        value = value.strip()
        if not _VTT_PATH.match(value):
            raise ValueError(f"must name a WebVTT file ending in .vtt, not {value!r}")
        return value
