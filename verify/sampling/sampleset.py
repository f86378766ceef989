"""``Case`` and ``SampleSet``: the inputs of one (group, op, dtype, convention), with labels."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from reference import ops
from reference.conventions import NOTE, Convention

DTYPES = ("float64", "float32")


@dataclass(frozen=True)
class Case:
    """One operation of one group, in one float type and one convention."""

    group: str
    op: str
    dtype: str = "float64"
    convention: Convention = NOTE

    def __post_init__(self) -> None:
        ops.op(self.group, self.op)  # raises UnknownOpError naming the bad name
        if self.dtype not in DTYPES:
            raise ValueError(f"dtype {self.dtype!r}; expected one of {', '.join(DTYPES)}")

    @property
    def spec(self) -> ops.Op:
        return ops.op(self.group, self.op)

    def input_sizes(self) -> list[int]:
        return ops.input_sizes(self.group, self.op, self.convention)

    def output_size(self) -> int:
        return ops.output_size(self.group, self.op, self.convention)

    def key(self) -> str:
        return f"{self.group}.{self.op}.{self.dtype}[{self.convention.key()}]"

    def __str__(self) -> str:
        return f"{self.group}.{self.op} ({self.dtype})"


@dataclass(frozen=True, eq=False)
class SampleSet:
    """Inputs of ``case``: ``inputs[k]`` is an (n, size) array of the dtype for the k-th input
    kind of the operation; ``regimes`` is the primary (angle) regime of each point; ``labels``
    holds every labelling axis (``angle``, ``translation``, ``lambda``, ``point``; a second
    element's axes carry a ``.1`` suffix); ``theta`` is the rotation angle the point was built
    from. ``spec`` is the JSON-able description of how the inputs were made."""

    case: Case
    inputs: tuple[np.ndarray, ...]
    regimes: np.ndarray
    labels: Mapping[str, np.ndarray] = field(default_factory=dict)
    theta: np.ndarray | None = None
    seed: int | None = None
    spec: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        sizes = self.case.input_sizes()
        if len(self.inputs) != len(sizes):
            raise ValueError(f"{self.case}: {len(self.inputs)} inputs, expected {len(sizes)}")
        n = len(self.regimes)
        dt = np.dtype(self.case.dtype)
        for kind, size, arr in zip(self.case.spec.inputs, sizes, self.inputs):
            if arr.dtype != dt or arr.shape != (n, size):
                raise ValueError(
                    f"{self.case}: {kind} input has {arr.dtype} {arr.shape}, "
                    f"expected {dt} {(n, size)}"
                )

    def __len__(self) -> int:
        return len(self.regimes)

    @property
    def n(self) -> int:
        return len(self.regimes)

    @cached_property
    def content_hash(self) -> str:
        """sha256 of the case, the spec and every input array's dtype, shape and bytes."""
        h = hashlib.sha256()
        h.update(self.case.key().encode())
        h.update(json.dumps(self.spec, sort_keys=True, default=str).encode())
        for arr in self.inputs:
            a = np.ascontiguousarray(arr)
            h.update(f"{a.dtype.str}{a.shape}".encode())
            h.update(a.tobytes())
        return h.hexdigest()

    def take(self, index: np.ndarray | slice) -> SampleSet:
        """The points at ``index`` (a new set; its spec records the selection)."""
        idx = np.arange(self.n)[index]
        return SampleSet(
            self.case,
            tuple(a[idx] for a in self.inputs),
            self.regimes[idx],
            {k: v[idx] for k, v in self.labels.items()},
            None if self.theta is None else self.theta[idx],
            self.seed,
            {**self.spec, "take": hashlib.sha256(idx.astype("<i8").tobytes()).hexdigest()[:16]},
        )
