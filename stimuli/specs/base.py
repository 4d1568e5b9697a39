"""Fields every trial of an Experiment.json may carry, whatever its ``stimulusType``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Literal, NoReturn

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

if TYPE_CHECKING:
    from stimuli.specs.input_device import InputPart
    from stimuli.specs.questions import Question
    from stimuli.specs.shared_control import SharedControlSpec


class SpecModel(BaseModel):
    """Base of every spec model: RemoteHRI's camelCase keys, unknown keys kept and passed on.

    Every float field is finite: numbers written as strings ("NaN", "-Infinity", "1e999") would
    otherwise become NaN or infinities that no JSON, browser or world can use.
    """

    model_config = ConfigDict(
        extra="allow", populate_by_name=True, str_strip_whitespace=False, allow_inf_nan=False
    )


class TrialSpec(SpecModel):
    """The keys shared by all stimulus types.

    ``instructions``/``postText`` may hold HTML written by the researcher; the client sanitises it.
    """

    stimulusType: str
    title: str | None = None
    instructions: str | None = None
    postText: str | None = None
    continueWith: Literal["button", "anyKey"] = "button"
    continueLabel: str = "Continue"
    blockName: str | None = Field(default=None, description="Set by RemoteHRI's server; ignored.")

    #: Fields the model fills from a legacy key, and that key: a problem with the field is
    #: reported at the key the file has (``{"humanAgent.x": "robotLocationX"}``).
    legacy_paths: ClassVar[dict[str, str]] = {}

    def validate_response(self, response: Any) -> list[tuple[str, str]]:
        """Problems with a participant's response to this trial as (path, message) pairs.

        The base trial accepts any JSON object; subclasses with questions check their answers.
        """
        if not isinstance(response, dict):
            return [("response", "must be a JSON object")]
        return []

    def ends_session(self, response: Any) -> bool:
        """Whether this response ends the participant's session (a declined consent)."""
        return False

    # What the platform reads of a trial whatever its type, typed: a type with the field
    # overrides its accessor, every other type has none (the server never probes for fields).

    def input_part(self) -> InputPart | None:
        """The trial's ``input`` device (``stimuli.specs.input_device``), if it has one."""
        return None

    def shared_control(self) -> SharedControlSpec | None:
        """The trial's ``sharedControl`` back end, if it has one."""
        return None

    def target_goal(self) -> int | None:
        """The trial's ``targetGoal`` (the one goal that counts), if it has one."""
        return None

    def key_map(self) -> dict[str, Any] | None:
        """The trial's ``keyMap`` overrides (a live trial's extra key), if it gives an object."""
        overrides = (self.model_extra or {}).get("keyMap")
        return overrides if isinstance(overrides, dict) else None

    def asked_questions(self) -> list[Question]:
        """The questions the trial asks (surveys, media followed by questions)."""
        return []

    def decline_message(self) -> str:
        """What the participant reads when this trial ended the session (a declined consent)."""
        return "Thank you."


class AxesMode(SpecModel):
    """Base of a control mode: a named, ordered subset of the controllable axes.

    Subclasses declare ``axes`` with their own axis names; a bare list (``["x", "y"]``) or a
    single axis name is accepted for ``{"axes": [...]}``.
    """

    name: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _bare_axes(cls, data: Any) -> Any:
        if isinstance(data, list | tuple | str):
            return {"axes": [data] if isinstance(data, str) else list(data)}
        return data

    @field_validator("axes", check_fields=False)
    @classmethod
    def _distinct(cls, axes: list[str]) -> list[str]:
        if len(set(axes)) != len(axes):
            raise ValueError(f"an axis appears twice in the mode {axes}")
        return axes


#: Where in a spec a problem is (pydantic's location: keys and indices).
Loc = tuple[str | int, ...]
Problem = tuple[Loc, str]


def refuse(problems: Sequence[Problem], value: Any) -> None:
    """Raise ``problems`` as one ``ValidationError`` at their own paths (pydantic prefixes the
    path of the model being validated); nothing when there are none."""
    if problems:
        raise_problems(problems, value)


def raise_problems(problems: Sequence[Problem], value: Any) -> NoReturn:
    details = [
        InitErrorDetails(
            type=PydanticCustomError("spec", "{message}", {"message": message}),
            loc=loc,
            input=value,
        )
        for loc, message in problems
    ]
    raise ValidationError.from_exception_data("spec", details)
