"""The one error type services raise; routes turn it into ``{"detail": {...}}`` responses."""

from __future__ import annotations


class FlowError(Exception):
    """A request the participant flow refuses, with an HTTP status and a stable code."""

    def __init__(
        self, status: int, code: str, message: str, errors: list[tuple[str, str]] | None = None
    ) -> None:
        super().__init__(message)
        self.status = status
        self.code = code
        self.message = message
        self.errors = errors or []

    def body(self) -> dict[str, object]:
        return {
            "code": self.code,
            "message": self.message,
            "errors": [{"path": p, "message": m} for p, m in self.errors],
        }
