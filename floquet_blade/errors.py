"""Exceptions raised by floquet_blade.

Every error caused by user input names the offending field, the value received and what
is allowed, so that a case file or an API call can be fixed without reading the source.
"""

from __future__ import annotations

__all__ = ["FloquetBladeError", "InputError", "CaseError", "AccuracyWarning", "PlausibilityWarning"]


class FloquetBladeError(Exception):
    """Base class of all errors raised by floquet_blade."""


class InputError(FloquetBladeError, ValueError):
    """A function argument is invalid.

    Parameters
    ----------
    field : str
        Name of the argument or option (``"period"``, ``"steps"``, ...).
    value : object
        The value received (None when the field is missing or its name is unknown: the
        message then names the field alone).
    allowed : str
        What would have been accepted.
    """

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        # (None: the field is missing, or its name itself is what is wrong)
        shown = f"{field}" if value is None else f"{field} = {value!r}"
        super().__init__(f"{shown} is invalid: {allowed}")


class CaseError(InputError):
    """A case (TOML file or :class:`~floquet_blade.case.data.Case`) is invalid.

    ``field`` is the dotted key, e.g. ``"blade.x_theta"`` or ``"rotor.hinge_offset"``;
    ``source`` (optional) is the file the case was read from.
    """

    def __init__(self, field: str, value: object, allowed: str, source: str | None = None):
        self.source = source
        super().__init__(field, value, allowed)
        if source:
            self.args = (f"{source}: {self.args[0]}",)


class AccuracyWarning(UserWarning):
    """A result failed its own accuracy check (see ``result.status`` / ``result.message``)."""


class PlausibilityWarning(UserWarning):
    """A case value is valid but outside what rotor blades have -- most often a unit mistake.

    ``key`` is the dotted key, ``value`` the value, ``plausible`` the plausible range and
    ``hint`` the likely mistake (see :mod:`floquet_blade.case.plausibility`). Turn it into
    an error with ``warnings.simplefilter("error", PlausibilityWarning)``.
    """

    def __init__(self, key: str, value: object, plausible: str, hint: str, message: str):
        self.key, self.value, self.plausible, self.hint = key, value, plausible, hint
        super().__init__(message)
