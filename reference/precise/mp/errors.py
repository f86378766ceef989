"""Why a point has no reference value (status UNDEFINED) or no trustworthy one (UNCERTIFIED)."""

from __future__ import annotations


class UndefinedError(ArithmeticError):
    """The operation is not defined at this input (singular Jacobian, zero quaternion, a
    rotation block with det ≤ 0, a non-positive scale, a non-finite input)."""


class NotInGroupError(UndefinedError):
    """An element input is outside the group's domain: a rotation block with det ≤ 0, a zero
    quaternion, a non-positive Sim(3) scale. ``evaluate_mp`` raises ``ValueError`` for it."""


class NotConvergedError(ArithmeticError):
    """An iteration did not reach the working precision within its step limit."""
