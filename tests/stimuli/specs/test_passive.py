"""Passive stimuli: the video's captions track."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from stimuli.types.video.spec import VideoSpec


def video(**keys: object) -> VideoSpec:
    return VideoSpec.model_validate({"stimulusType": "video", "src": "media/robot.webm", **keys})


def test_captions_name_a_webvtt_file_with_language_and_label() -> None:
    spec = video(captions=" media/robot.vtt ", captionsLanguage="de-CH", captionsLabel="Deutsch")
    served = spec.model_dump(mode="json")
    assert served["captions"] == "media/robot.vtt"
    assert served["captionsLanguage"] == "de-CH"
    assert served["captionsLabel"] == "Deutsch"
    defaults = video().model_dump(mode="json")
    assert defaults["captions"] is None
    assert (defaults["captionsLanguage"], defaults["captionsLabel"]) == ("en", "Captions")
    assert (
        video(captions="https://example.org/c.VTT?v=2").captions == "https://example.org/c.VTT?v=2"
    )


@pytest.mark.parametrize(
    ("keys", "where"),
    [
        ({"captions": "media/robot.srt"}, "captions"),
        ({"captions": ""}, "captions"),
        ({"captions": "media/robot.vtt", "captionsLanguage": "english please"}, "captionsLanguage"),
        ({"captions": "media/robot.vtt", "captionsLabel": ""}, "captionsLabel"),
    ],
)
def test_bad_captions_are_refused_at_their_key(keys: dict[str, object], where: str) -> None:
    with pytest.raises(ValidationError) as caught:
        video(**keys)
    assert [e["loc"] for e in caught.value.errors()] == [(where,)]
