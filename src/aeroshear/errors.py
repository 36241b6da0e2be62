"""Exceptions with the information a user needs to act on them.

The CLI maps :class:`InputError` to exit code 2 and :class:`NumericalError` to
exit code 3; neither ever prints a traceback.
"""

from __future__ import annotations

__all__ = ["AeroshearError", "InputError", "NumericalError", "ValidityError"]


class AeroshearError(Exception):
    """Base class of all aeroshear errors."""


class InputError(AeroshearError, ValueError):
    """Invalid input: names the file, the key, the value and what is allowed.

    Parameters
    ----------
    message : str
        What is wrong and what is allowed.
    file : str, optional
        Problem file path.
    key : str, optional
        Dotted key, e.g. ``"wing.sweep"``.
    value : object, optional
        The offending value as given.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None,
                 value: object = None, allowed: str | None = None):
        self.file = file
        self.key = key
        self.value = value
        self.allowed = allowed
        self.message = message
        super().__init__(self.format())

    def format(self) -> str:
        where = []
        if self.file:
            where.append(str(self.file))
        if self.key:
            where.append(f"key '{self.key}'")
        head = ": ".join([", ".join(where)] if where else [])
        text = self.message
        if self.value is not None:
            text += f" (got {self.value!r})"
        if self.allowed:
            text += f"; allowed: {self.allowed}"
        return f"{head}: {text}" if head else text


class ValidityError(InputError):
    """A flight condition outside the validity of a formula (e.g. transonic)."""


class NumericalError(AeroshearError, RuntimeError):
    """A solver failed to converge; carries diagnostics (dict of numbers/strings)."""

    def __init__(self, message: str, diagnostics: dict | None = None):
        self.diagnostics = dict(diagnostics or {})
        self.message = message
        super().__init__(self.format())

    def format(self) -> str:
        if not self.diagnostics:
            return self.message
        diag = "; ".join(f"{k} = {v}" for k, v in self.diagnostics.items())
        return f"{self.message} [{diag}]"
