"""The one exception of the discrete model, shared by every module of the package."""

from __future__ import annotations

__all__ = ["ModelError"]


class ModelError(ValueError):
    """The pieces of a model do not fit together.

    Parameters
    ----------
    message : str
        What is wrong and what would be right.
    key : str, optional
        The scene-file key the problem is about (``"lattice.weights"``,
        ``"initial.factor"``, ``"leaders[0]"``, ...), so a scene reader can point
        at the offending line without parsing the message; ``None`` when the
        problem is not about one key.
    """

    def __init__(self, message: str = "", *, key: str | None = None) -> None:
        super().__init__(message)
        self.key = key

    def __reduce__(self):  # keep the key across pickling (process pools)
        return (_rebuild, (type(self), str(self), self.key))


ModelError.__module__ = "discrete.model"  # where users import it from


def _rebuild(cls: type, message: str, key: str | None) -> ModelError:
    return cls(message, key=key)
