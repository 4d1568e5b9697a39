"""What the participant API returns (the client's TypeScript types are generated from these)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field

from server.core.required_input import RequiredInput

SessionStatus = Literal["active", "completed", "declined", "abandoned"]


class ExperimentRef(BaseModel):
    slug: str
    name: str
    files_base: str = Field(description="URL folder that relative media paths resolve against.")
    required_input: list[RequiredInput] = Field(
        default_factory=list,
        description="The devices the study can be done with, any one enough (the file's "
        "requiredInput, else inferred from its trials); [] when a touch screen will do.",
    )


class TrialView(BaseModel):
    trial_index: int
    trial_id: str = Field(description="JSON path of the trial in the experiment file.")
    trial_type: str
    block_name: str | None
    active: bool = Field(description="Simulated live on the server (robot worlds).")
    spec: dict[str, Any]


class Completion(BaseModel):
    code: str | None
    redirect_url: str | None
    message: str


class SessionState(BaseModel):
    session_id: str
    status: SessionStatus
    experiment: ExperimentRef
    trial_index: int
    trial_count: int
    trial: TrialView | None
    completion: Completion | None


class SessionCredentials(BaseModel):
    session_id: str = Field(min_length=1, max_length=64)
    token: str = Field(min_length=1, max_length=200)


class StartRequest(BaseModel):
    url_params: dict[str, str] = Field(default_factory=dict)
    resume: SessionCredentials | None = None
    start_key: str | None = Field(
        default=None,
        min_length=16,
        max_length=128,
        pattern=r"^[A-Za-z0-9_-]+$",
        description="A random key the client makes before its first start and sends again "
        "with every retry of that start: a retry whose first answer was lost gets the session "
        "that start made (with a new token) instead of a 409 started_elsewhere.",
    )


class StartResponse(BaseModel):
    session_id: str
    token: str
    resumed: bool


class ResultSubmission(BaseModel):
    trial_index: int = Field(ge=0)
    trial_id: str = Field(max_length=200, pattern=r"^[^\x00]*$")
    response: Any = None
    rt_ms: float | None = Field(default=None, ge=0, allow_inf_nan=False)
    client: dict[str, Any] = Field(default_factory=dict)


class ExperimentSummary(BaseModel):
    slug: str
    name: str
    version: str
    allow_anonymous: bool = Field(
        description="The file's allowAnonymous: whether the start page / offers it to a visitor "
        "whose link carries no participant id (PROLIFIC_PID, workerId, participantId)."
    )


class ExperimentDetail(ExperimentSummary):
    resume_policy: Literal["resume", "restart", "block"]
    trial_count_hint: int = Field(description="Trials of the file (a session may get fewer).")


class ProblemItem(BaseModel):
    path: str
    message: str


class ErrorBody(BaseModel):
    code: str
    message: str
    errors: list[ProblemItem] = Field(default_factory=list)


class ErrorResponse(BaseModel):
    detail: ErrorBody
