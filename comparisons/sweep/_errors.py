"""The one error of the sweep wing: a bad sweep file or point, one line naming file and key."""

from __future__ import annotations

from pathlib import Path

from ..errors import UserError

__all__ = ["SweepError"]


class SweepError(UserError):
    """A sweep file is unreadable or one of its points is not a valid scene."""

    def __init__(self, file: str | Path, key: str, problem: str) -> None:
        self.file = str(file)
        self.key = key
        self.problem = " ".join(str(problem).split())
        super().__init__(f"{self.file}: {self.key}: {self.problem}")
