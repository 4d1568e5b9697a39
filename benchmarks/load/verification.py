"""What a lane's verification found: counts and the problems, printed as one line."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Verification:
    """The stored data of one lane checked against what the participants were acknowledged."""

    source: str
    sessions: int = 0
    answers: int = 0
    problems: list[str] = field(default_factory=list)
    #: Set when there was nothing to check (a lane without a store, e.g. the bare server).
    skipped: str | None = None

    @property
    def ok(self) -> bool:
        return not self.problems

    def line(self) -> str:
        """``verified (source): N sessions, M answers, ok`` or the count of problems."""
        if self.skipped:
            return f"not verified: {self.skipped}"
        status = "ok" if self.ok else f"{len(self.problems)} PROBLEMS"
        return (
            f"verified ({self.source}): {self.sessions} finished, {self.answers} answers, {status}"
        )
