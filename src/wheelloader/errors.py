"""User-facing errors.

Every mistake in user input (a config field out of range, a malformed CSV row,
a non-physical argument) raises :class:`InputError`. It subclasses
``ValueError`` so library callers can catch it the usual way; the CLI turns it
into one line on stderr and exit code 2.
"""

from __future__ import annotations

from typing import Any

__all__ = ["InputError", "SimulationError", "describe_bad_value", "short_repr", "MAX_VALUE_CHARS"]

MAX_VALUE_CHARS = 80
"""Longest value shown in an error message (characters); a value is never printed whole, so a
huge or hostile input cannot flood the terminal."""


def short_repr(value: Any, limit: int = MAX_VALUE_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters (``...`` and the full length appended)."""
    try:
        text = repr(value)
    except Exception:  # a hostile __repr__
        text = f"<{type(value).__name__}>"
    if len(text) > limit:
        text = f"{text[:limit]}... ({len(text)} characters)"
    return text.replace("\n", " ")


def describe_bad_value(
    field: str, value: Any, allowed: str, *, source: str | None = None, row: int | None = None
) -> str:
    """Format the standard one-line message: where, which field, what value, what is allowed."""
    where = ""
    if source is not None:
        where = f"{source}"
        if row is not None:
            where += f", row {row}"
        where += ": "
    elif row is not None:
        where = f"row {row}: "
    return f"{where}{field} = {short_repr(value)} is not allowed; {allowed}"


class InputError(ValueError):
    """Bad user input. The message is one line naming source, field, value and what is allowed."""

    def __init__(
        self,
        message: str | None = None,
        *,
        field: str | None = None,
        value: Any = None,
        allowed: str | None = None,
        source: str | None = None,
        row: int | None = None,
    ) -> None:
        if message is None:
            if field is None or allowed is None:
                raise TypeError("InputError needs a message or field and allowed")
            message = describe_bad_value(field, value, allowed, source=source, row=row)
        elif source is not None and not message.startswith(str(source)):
            message = f"{source}: {message}"
        self.field = field
        self.value = value
        self.allowed = allowed
        self.source = source
        self.row = row
        super().__init__(message)


class SimulationError(RuntimeError):
    """A simulation could not continue (non-finite state, instability).

    ``step`` and ``particle`` say where it happened; ``checkpoint`` is the path of
    the state saved when it stopped, if any.
    """

    def __init__(
        self, message: str, *, step: int | None = None, particle: int | None = None,
        checkpoint: str | None = None,
    ) -> None:
        self.step = step
        self.particle = particle
        self.checkpoint = checkpoint
        if checkpoint:
            message = f"{message} (checkpoint saved to {checkpoint})"
        super().__init__(message)
