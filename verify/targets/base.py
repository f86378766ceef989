"""The target protocol: a float implementation under test, described as data.

A ``Target`` declares its name, version, conventions (a ``reference.conventions.Convention``),
the dtypes it supports (``"float64"``, ``"float32"``) and the operations it offers, named as in
``reference.ops``. Each operation is a plain function taking one array per input kind, shape
``(n, size)`` with the sizes of ``reference.ops.input_sizes``, and returning an array of shape
``(n, output_size)``. Inputs arrive in the dtype of the case; the function should compute in it.
Operations a target does not offer are skipped by the harness and listed as skipped.

Example::

    import numpy as np
    from verify.targets import Target

    target = Target("mylib", "1.2", dtypes=("float64",))

    @target.op("SO2", "exp")
    def so2_exp(theta):                     # theta: (n, 1)
        c, s = np.cos(theta[:, 0]), np.sin(theta[:, 0])
        return np.stack([c, -s, s, c], axis=1)  # (n, 4), row-major 2×2

Save it as ``mylib_target.py`` and name it ``mylib_target.py:target`` (or
``package.module:target`` when importable). ``TargetInfo`` is what the harness knows of a
target: the same metadata with the input and output sizes, as declared in a worker's
handshake (``verify/worker/PROTOCOL.md``).

This module imports only the standard library, numpy and the light ``reference.ops`` /
``reference.conventions`` contract, because it also runs inside worker processes under other
interpreters (Python ≥ 3.8, numpy 1.x or 2.x).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

# typing, not collections.abc: aliases below are subscripted at run time (Python 3.8).
from typing import Any, Callable, Iterable, Mapping, Sequence  # noqa: UP035

import numpy as np

from reference import ops as catalogue
from reference.conventions import NOTE, Convention, ConventionError

DTYPES = ("float64", "float32")

OpFunction = Callable[..., Any]


class TargetError(ValueError):
    """A target is declared wrongly, or asked for something it does not offer."""


class TargetInputError(TargetError):
    """A batch handed to a target does not match the operation's inputs."""


@dataclass(frozen=True)
class OpSignature:
    """Floats per point of each input, and of the output, of one (group, op)."""

    inputs: tuple[int, ...]
    output: int


@dataclass(frozen=True)
class TargetInfo:
    """What the harness knows about a target: its metadata and the signatures it offers."""

    name: str
    version: str
    convention: Convention
    dtypes: tuple[str, ...]
    ops: Mapping[tuple[str, str], OpSignature]
    description: str = ""

    def offers(self, group: str, op: str, dtype: str | None = None) -> bool:
        return (group, op) in self.ops and (dtype is None or dtype in self.dtypes)

    def skipped(self, wanted: Iterable[tuple[str, str]]) -> list[tuple[str, str]]:
        """The (group, op) pairs of ``wanted`` that this target does not offer, in order."""
        return [key for key in wanted if key not in self.ops]

    def to_dict(self) -> dict[str, Any]:
        """The ``target`` object of the worker handshake (PROTOCOL.md, "hello")."""
        return {
            "name": self.name,
            "version": self.version,
            "description": self.description,
            "convention": self.convention.to_dict(),
            "dtypes": list(self.dtypes),
            "ops": [
                {"group": g, "op": o, "inputs": list(sig.inputs), "output": sig.output}
                for (g, o), sig in self.ops.items()
            ],
        }

    @classmethod
    def from_dict(cls, data: Any) -> TargetInfo:
        """Parse and check a handshake's ``target`` object; ``TargetError`` names the field.

        The declared sizes must agree with ``reference.ops`` for the declared convention, so a
        worker written in another language cannot silently disagree about a layout.
        """
        if not isinstance(data, dict):
            raise TargetError(f"target must be a JSON object, got {type(data).__name__}")
        for key in ("name", "version"):
            if not isinstance(data.get(key), str) or not data.get(key):
                raise TargetError(f"target field {key!r} must be a non-empty string, "
                                  f"got {data.get(key)!r}")
        description = data.get("description", "")
        if not isinstance(description, str):
            raise TargetError(f"target field 'description' must be a string, got {description!r}")
        conv_data = data.get("convention")
        if not isinstance(conv_data, dict):
            raise TargetError(f"target field 'convention' must be an object, got {conv_data!r}")
        try:
            convention = Convention.from_dict(conv_data)
        except (ConventionError, TypeError) as exc:
            raise TargetError(f"target field 'convention': {exc}") from None
        dtypes = _check_dtypes(data.get("dtypes"), "target field 'dtypes'")
        raw_ops = data.get("ops")
        if not isinstance(raw_ops, list):
            raise TargetError(f"target field 'ops' must be a list, got {raw_ops!r}")
        signatures: dict[tuple[str, str], OpSignature] = {}
        for i, entry in enumerate(raw_ops):
            where = f"target field 'ops'[{i}]"
            if not isinstance(entry, dict):
                raise TargetError(f"{where} must be an object, got {entry!r}")
            group, op = entry.get("group"), entry.get("op")
            if not isinstance(group, str) or not isinstance(op, str):
                raise TargetError(f"{where} needs string fields 'group' and 'op', got {entry!r}")
            try:
                expected = signature(group, op, convention)
            except catalogue.UnknownOpError as exc:
                raise TargetError(f"{where}: {exc}") from None
            declared = OpSignature(_int_tuple(entry.get("inputs"), f"{where}.inputs"),
                                   _int_tuple([entry.get("output")], f"{where}.output")[0])
            if declared != expected:
                raise TargetError(
                    f"{where} ({group}.{op}) declares inputs {list(declared.inputs)} -> output "
                    f"{declared.output}, but reference.ops gives inputs {list(expected.inputs)} "
                    f"-> output {expected.output} for convention {convention.key()}"
                )
            if (group, op) in signatures:
                raise TargetError(f"{where}: {group}.{op} declared twice")
            signatures[(group, op)] = declared
        return cls(data["name"], data["version"], convention, dtypes,
                   MappingProxyType(signatures), description)


def signature(group: str, op: str, convention: Convention = NOTE) -> OpSignature:
    """Sizes of ``group.op`` in ``convention``, from the operation catalogue."""
    return OpSignature(tuple(catalogue.input_sizes(group, op, convention)),
                       catalogue.output_size(group, op, convention))


class Target:
    """A float implementation: metadata plus a mapping (group, op) → function.

    ``python`` optionally names the interpreter the target must run in (see
    ``verify.worker.WorkerClient.for_target``); the worker then imports this module there.
    """

    def __init__(
        self,
        name: str,
        version: str = "0",
        *,
        convention: Convention = NOTE,
        dtypes: Sequence[str] = ("float64",),
        description: str = "",
        python: str | None = None,
    ) -> None:
        if not isinstance(name, str) or not name:
            raise TargetError(f"target name must be a non-empty string, got {name!r}")
        if not isinstance(convention, Convention):
            raise TargetError(f"target {name!r}: convention must be a Convention, "
                              f"got {type(convention).__name__}")
        self.name = name
        self.version = str(version)
        self.convention = convention
        self.dtypes = _check_dtypes(list(dtypes), f"target {name!r} dtypes")
        self.description = description
        self.python = python
        self._ops: dict[tuple[str, str], OpFunction] = {}
        self._derivatives: dict[tuple[str, str], OpFunction] = {}

    def __repr__(self) -> str:
        ops = ", ".join(f"{g}.{o}" for g, o in self._ops)
        return f"Target({self.name!r}, {self.version!r}, ops=[{ops}])"

    @property
    def ops(self) -> Mapping[tuple[str, str], OpFunction]:
        return MappingProxyType(self._ops)

    def add(self, group: str, op: str, function: OpFunction) -> OpFunction:
        """Offer ``group.op`` (names from ``reference.ops``), computed by ``function``."""
        try:
            catalogue.op(group, op)
        except catalogue.UnknownOpError as exc:
            raise TargetError(f"target {self.name!r}: {exc}") from None
        if not callable(function):
            raise TargetError(f"target {self.name!r}: {group}.{op} is not callable")
        if (group, op) in self._ops:
            raise TargetError(f"target {self.name!r}: {group}.{op} registered twice")
        self._ops[(group, op)] = function
        return function

    def op(self, group: str, op: str) -> Callable[[OpFunction], OpFunction]:
        """Decorator form of ``add``."""
        return lambda function: self.add(group, op, function)

    def offers(self, group: str, op: str) -> bool:
        return (group, op) in self._ops

    @property
    def derivatives(self) -> Mapping[tuple[str, str], OpFunction]:
        return MappingProxyType(self._derivatives)

    def add_derivative(self, group: str, op: str, function: OpFunction) -> OpFunction:
        """For autodiff targets: the library's own derivative of ``group.op``, checked by
        ``verify.autodiff``. ``function(x)`` takes the op's input batch in the case's dtype and
        returns, as the library's autodiff computes it in that dtype:

        ``exp``: x = τ, shape (n, dof); D[p, k, i] = ∂ Exp(τ_p)_k / ∂τ_i, shape
        (n, out_size, dof): every entry of the output element in the target's layout (its
        convention: a row-major matrix, or [q, t] in its quaternion order) with respect to every
        tangent entry (the convention's order). Reference: d/dε Exp(τ + ε e_i) at ε = 0 in that
        layout (for a matrix Exp(τ)·(J_r(τ) e_i)^).

        ``log``: x = X, shape (n, element_size); D[p, j, i] = ∂/∂δ_i Log(X_p · Exp(δ))_j at
        δ = 0, shape (n, dof, dof), with the target's own compose and Exp inside the autodiff
        (so the library's extension of its parameters off the group does not matter).
        Reference: J_r⁻¹(Log X), row j, column i, in the convention's tangent order.

        Only ``exp`` and ``log`` are checked; a derivative of any other one-input op may be
        registered but is not."""
        if (group, op) not in self._ops:
            raise TargetError(f"target {self.name!r}: derivative of {group}.{op}, which the "
                              f"target does not offer")
        if len(catalogue.op(group, op).inputs) != 1:
            raise TargetError(f"target {self.name!r}: derivatives are checked for one-input "
                              f"ops only, not {group}.{op}")
        if (group, op) in self._derivatives:
            raise TargetError(f"target {self.name!r}: derivative of {group}.{op} registered "
                              f"twice")
        self._derivatives[(group, op)] = function
        return function

    def derivative(self, group: str, op: str) -> Callable[[OpFunction], OpFunction]:
        """Decorator form of ``add_derivative``."""
        return lambda function: self.add_derivative(group, op, function)

    def info(self) -> TargetInfo:
        sigs = {key: signature(*key, self.convention) for key in self._ops}
        return TargetInfo(self.name, self.version, self.convention, self.dtypes,
                          MappingProxyType(sigs), self.description)

    def run(self, group: str, op: str, inputs: Sequence[np.ndarray], dtype: str) -> Any:
        """Check a batch against the signature and call the op; the result is returned as is.

        Raises ``TargetError`` for an op or dtype not offered and ``TargetInputError`` for a
        batch of the wrong shape; whatever the function raises propagates.
        """
        if (group, op) not in self._ops:
            raise TargetError(f"target {self.name!r} does not offer {group}.{op}")
        if dtype not in self.dtypes:
            raise TargetError(f"target {self.name!r} does not support dtype {dtype!r} "
                              f"(supports {', '.join(self.dtypes)})")
        sig = signature(group, op, self.convention)
        if len(inputs) != len(sig.inputs):
            raise TargetInputError(f"{group}.{op} takes {len(sig.inputs)} input array(s), "
                                   f"got {len(inputs)}")
        n = None
        for i, (array, size) in enumerate(zip(inputs, sig.inputs)):
            shape = getattr(array, "shape", None)
            if shape is None or len(shape) != 2 or shape[1] != size or (n is not None and
                                                                        shape[0] != n):
                want = f"({'n' if n is None else n}, {size})"
                raise TargetInputError(f"{group}.{op} input {i} must have shape {want}, "
                                       f"got {shape}")
            n = shape[0]
        return self._ops[(group, op)](*inputs)


def check_output(result: Any, n: int, size: int, dtype: str) -> str | None:
    """Why ``result`` is not an (n, size) array of ``dtype`` floats, or None when it is."""
    shape = getattr(result, "shape", None)
    if shape is None:
        return f"returned {type(result).__name__}, not an array"
    if tuple(shape) != (n, size):
        return f"returned shape {tuple(shape)}, expected ({n}, {size})"
    kind = getattr(getattr(result, "dtype", None), "kind", None)
    if kind not in ("f", "i", "u", "b"):
        return f"returned dtype {getattr(result, 'dtype', None)}, expected {dtype}"
    return None


def _check_dtypes(value: Any, where: str) -> tuple[str, ...]:
    if not isinstance(value, (list, tuple)) or not value:
        raise TargetError(f"{where} must be a non-empty list of {', '.join(DTYPES)}, "
                          f"got {value!r}")
    for d in value:
        if d not in DTYPES:
            raise TargetError(f"{where}: unknown dtype {d!r}; known: {', '.join(DTYPES)}")
    return tuple(value)


def _int_tuple(value: Any, where: str) -> tuple[int, ...]:
    if not isinstance(value, list) or not all(
        isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in value
    ):
        raise TargetError(f"{where} must be a list of positive integers, got {value!r}")
    return tuple(value)
