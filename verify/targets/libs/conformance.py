"""Does a target's declared convention match what it computes? A check at generic points.

``check_conformance(spec)`` runs every op the target offers, in float64, at a few points of the
``medium`` regime (θ well inside (0, π); translations of order one and 1e-2 ≤ |λ| ≤ 20 first,
where the draw has such points: ``_generic_rows``), and compares with the reference in the
declared convention. A wrong convention shows as an O(1) error, not as a rounding error, so the
tolerance is loose (1e-6 relative). Each op is reported with the
convention fields that apply to it (``verify.catalogue.fields_for``) and their declared values.

Where the outputs disagree, the diagnosis changes the declared convention one applicable field
at a time (and the Jacobian side: ``jl`` ↔ ``jr``), then two at a time, and so on, and keeps
the smallest changes under which the outputs agree with the reference: "declared
tangent_order=rho_phi, the library computes phi_rho", with the max relative error under both
and one input (hex) with the library's output and the reference's under both. A change that
lays the inputs out differently as floats is tested on the library's outputs at the harness's
own inputs, read in the changed convention; one under which those inputs are no longer group
elements (a Sim(3) matrix in the other ``sim3_matrix`` form) is tested by calling the library
again on the same points laid out in it. An op whose call fails (a crash, a wrong shape) is
reported as failed, not as a mismatch.

``check_conventions(spec)`` is the short form the adapter tests use: the ``Mismatch`` of each op
that does not conform. ``to_dict`` is the strict-JSON document
(``verify/schemas/conformance.schema.json``) and ``render`` the text that
``lieverify conformance`` prints.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from reference.conventions import Convention

TOLERANCE = 1e-6
SIDES = {"jl": "jr", "jr": "jl", "jl_inv": "jr_inv", "jr_inv": "jl_inv",
         "jl_inv_log": "jr_inv_log", "jr_inv_log": "jl_inv_log"}
DTYPE = "float64"
FORMAT = "lieverify-conformance"
VERSION = 1
SIDE = "op"
"""The name a change of the Jacobian side goes by, beside the convention fields."""

GENERIC_TRANSLATION = "t_unit"
GENERIC_LAMBDA = (1e-2, 20.0)
"""Besides a ``medium`` angle, what makes a point generic: a translation of order one and, in
Sim(3), a scale λ far enough from 0 that the two matrix forms differ by O(1), not by O(λ)."""


# --- the result ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Change:
    """One declared value the outputs say is something else: a convention field, or ``op``
    (the other Jacobian side)."""

    field: str
    declared: str
    computed: str

    def __str__(self) -> str:
        if self.field == SIDE:
            return (f"declared {self.declared}, the library computes {self.computed} (the other "
                    f"Jacobian side)")
        return f"declared {self.field}={self.declared}, the library computes {self.computed}"

    def label(self) -> str:
        """What the library computes: ``tangent_order=phi_rho``, or the op (``jr``)."""
        return self.computed if self.field == SIDE else f"{self.field}={self.computed}"


@dataclass(frozen=True)
class Point:
    """One input (each input's floats as ``float.hex``) and the outputs there."""

    inputs: tuple[tuple[str, ...], ...]
    library: tuple[str, ...]
    reference: tuple[str, ...]


@dataclass(frozen=True)
class Fit:
    """Changes of the declaration under which the library's outputs agree with the reference:
    ``error`` is the max relative error under them, ``point`` the outputs at one input laid out
    in ``convention`` (the harness's own input, when the change reads the same floats)."""

    changes: tuple[Change, ...]
    convention: Convention
    op: str
    error: float
    point: Point

    def label(self) -> str:
        return ", ".join(c.label() for c in self.changes)


@dataclass
class OpConformance:
    """One op: the convention fields that apply (declared values), and the verdict.

    ``status``: ``conforms``, ``disagrees`` (relative error above ``TOLERANCE`` under the
    declared convention; ``fits`` the smallest changes that explain it, empty when none does)
    or ``failed`` (the call did not return an output of the op's shape: ``failure``)."""

    group: str
    op: str
    fields: dict[str, str]
    status: str
    error: float | None = None
    nonfinite_points: int = 0
    failure_kind: str | None = None
    failure: str | None = None
    worst: Point | None = None
    fits: list[Fit] = field(default_factory=list)

    @property
    def name(self) -> str:
        return f"{self.group}.{self.op}"

    def verdict(self) -> str:
        """The table's last column."""
        if self.status == "conforms":
            return "conforms"
        if self.status == "failed":
            return f"FAILED ({self.failure_kind})"
        if not self.fits:
            return "DISAGREES: no convention fits"
        return "DISAGREES: " + " or ".join(
            "+".join("Jacobian side" if c.field == SIDE else c.field for c in f.changes)
            for f in self.fits)

    def _nothing_fits(self) -> str:
        side = " or of the Jacobian side" if self.op in SIDES else ""
        if self.fields:
            return f"no change of the fields that apply ({', '.join(self.fields)}){side} fits"
        return f"no convention field applies{side and ' (nor does the Jacobian side fit)'}"

    def summary(self) -> str:
        """What disagrees, or why the op failed (with the worker's message)."""
        if self.status == "failed":
            return f"{self.name}: the call failed ({self.failure_kind}): {self.failure}"
        if self.status == "conforms":
            return f"{self.name}: conforms (max relative error {_g(self.error)})"
        if not self.fits:
            return (f"{self.name}: max relative error {_g(self.error)} under the declared "
                    f"convention, and {self._nothing_fits()}: the op is wrong, not its "
                    f"declared convention")
        return f"{self.name}: " + "; or ".join(
            ", ".join(map(str, f.changes)) for f in self.fits)


@dataclass
class Mismatch:
    """An op that does not conform, in short (``check_conventions``)."""

    group: str
    op: str
    error: float  # max normwise relative error over the points, against the declared convention
    fits: list[str]  # the changes under which the outputs agree with the reference
    message: str

    def __str__(self) -> str:
        return self.message


@dataclass
class Conformance:
    """Every op measured for one target."""

    target: str
    version: str
    convention: Convention
    points: int
    seed: int
    ops: list[OpConformance] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """At least one op measured, and every one conforms."""
        return bool(self.ops) and all(o.status == "conforms" for o in self.ops)

    def counts(self) -> dict[str, int]:
        return {s: sum(o.status == s for o in self.ops)
                for s in ("conforms", "disagrees", "failed")}

    def mismatches(self) -> list[Mismatch]:
        return [Mismatch(o.group, o.op, math.inf if o.error is None else o.error,
                         [f.label() for f in o.fits], f"{self.target} {o.summary()}")
                for o in self.ops if o.status != "conforms"]


# --- measuring -------------------------------------------------------------------------------


def _double_cover(group: str, op: str, conv: Convention, got: np.ndarray,
                  want: np.ndarray) -> np.ndarray:
    """``got`` with each quaternion turned to the sign of ``want``'s (q and −q are one
    rotation) and, for SO(3)/S³ Log, each other-branch output φ(1 − 2π/θ) mapped back to φ, so
    that only a wrong convention, not the double cover, shows as a mismatch. Euler angles that
    rebuild the reference's rotation are taken as the reference's: the other decomposition
    (α ± π, π − β or −β, γ ± π: another canonical range) and any split of α ± γ at the lock
    are the same rotation; the range and the lock choice are the gate's to judge."""
    from reference import ops as catalogue

    kind = catalogue.op(group, op).output
    out = np.array(got, np.float64, copy=True)
    if kind == "euler":
        from reference import euler
        from verify.exemplary.euler import from_euler

        rebuild = from_euler(euler.sequence_of_op(op).name)
        with np.errstate(invalid="ignore"):
            same = np.linalg.norm(rebuild(out) - rebuild(np.asarray(want, np.float64)),
                                  axis=1) <= TOLERANCE
        out[same] = want[same]
    if kind == "quaternion" or (kind == "element" and (
            group == "S3" or (group in ("SE3", "Sim3") and conv.rotation_form == "quaternion"))):
        flip = np.sum(out[:, :4] * want[:, :4], axis=1) < 0
        out[flip, :4] *= -1
    if op == "log" and group in ("SO3", "S3"):
        theta = np.linalg.norm(want, axis=1, keepdims=True)
        other = want * (1 - 2 * np.pi / np.where(theta > 0, theta, 1.0))
        near = np.linalg.norm(out - other, axis=1) <= TOLERANCE * np.maximum(
            np.linalg.norm(other, axis=1), np.finfo(np.float64).tiny)
        out[near] = want[near]
    return out


def _relerrs(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    """Normwise relative error per point (inf where it is not finite)."""
    num = np.linalg.norm(got - want, axis=1)
    den = np.maximum(np.linalg.norm(want, axis=1), np.finfo(np.float64).tiny)
    with np.errstate(invalid="ignore", over="ignore"):
        err = num / den
    return np.where(np.isfinite(err), err, np.inf)


def _generic_rows(group: str, regimes, labels: dict, tangents: np.ndarray, n: int) -> np.ndarray:
    """Up to ``n`` rows of a draw with a ``medium`` angle (for Euler angles: a ``generic`` β,
    far from the lock, where only one answer is in the canonical ranges), in draw order: first
    those whose λ is generic too (Sim(3)), then those whose translation is; the first ``n``
    rows when no angle is medium."""
    medium = np.flatnonzero(np.isin(np.asarray(regimes), ("medium", "generic")))
    if medium.size == 0:
        return np.arange(min(n, len(regimes)))
    score = np.zeros(medium.size, np.int64)
    if "translation" in labels:
        score += np.asarray(labels["translation"])[medium] == GENERIC_TRANSLATION
    if group == "Sim3":  # λ is the last tangent entry in both tangent orders
        lam = np.abs(tangents[medium, -1])
        score += 2 * ((lam >= GENERIC_LAMBDA[0]) & (lam <= GENERIC_LAMBDA[1]))
    return np.sort(medium[np.argsort(-score, kind="stable")[:n]])


def _exp_at(source, rows: np.ndarray) -> np.ndarray:
    """The rounded reference Exp of ``source``'s tangents at ``rows`` (its own op: Exp, or
    from_euler of the Euler angles a to_euler's rotations come from); zeros elsewhere (rows
    that are drawn but not used: a subnormal θ alone can take the reference seconds)."""
    from reference import ops as catalogue

    c = source.case
    tangents = source.inputs[0]
    out = np.zeros((len(tangents), catalogue.output_size(c.group, c.op, c.convention)),
                   np.dtype(c.dtype))
    out[rows] = _reference(c.group, c.op, [tangents[rows]], c.convention)
    return out


def _points(case, n: int, seed: int) -> list[np.ndarray]:
    """``n`` generic points of ``case`` (``_generic_rows``), drawn as the harness draws them."""
    from verify.sampling.inputs import OFFSET_OPS, assemble, sample, sources

    total = max(4 * n, 64)
    src = sources(case, total, seed)
    if not src:  # tangent inputs only: nothing to exponentiate
        s = sample(case, total, seed)
        rows = _generic_rows(case.group, s.regimes, s.labels, s.inputs[0], n)
    else:  # the op's regimes are its first element's: Exp only where they will be used
        first = src[0]
        regimes = np.asarray(first.regimes)
        if case.op in OFFSET_OPS and len(src) > 1:
            # the angle from X to Y = X·Exp(δ) generic too: not 0, not a half-turn, where
            # X⁻¹Y has two Logs and ⊖, interpolate and slerp two answers
            regimes = np.where(np.asarray(src[1].regimes) == "medium", regimes, "offset")
        rows = _generic_rows(first.case.group, regimes, first.labels, first.inputs[0], n)
        s = assemble(case, total, seed, [_exp_at(x, rows) for x in src], src)
    return [a[rows] for a in s.inputs]


def _draw(group: str, op: str, conv: Convention, n: int, seed: int) -> list[np.ndarray]:
    from verify.sampling.sampleset import Case

    return _points(Case(group, op, DTYPE, conv), n, seed)


def _reference(group, op, inputs, convention) -> np.ndarray:
    from reference.precise import evaluate

    return evaluate(group, op, inputs, convention, dtype=DTYPE).rounded


def _hex(row: np.ndarray) -> tuple[str, ...]:
    return tuple(float(x).hex() for x in row)


def _point(inputs: Sequence[np.ndarray], got: np.ndarray, want: np.ndarray, i: int) -> Point:
    return Point(tuple(_hex(a[i]) for a in inputs), _hex(got[i]), _hex(want[i]))


@dataclass
class _Measured:
    """The library's outputs at the harness's inputs in the declared convention."""

    group: str
    op: str
    convention: Convention
    inputs: list[np.ndarray]
    got: np.ndarray


def _errors(group: str, op: str, conv: Convention, inputs,
            got: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-point relative errors of ``got`` against the reference's ``op`` in ``conv`` at
    ``inputs``, and that reference."""
    want = _reference(group, op, inputs, conv)
    return _relerrs(_double_cover(group, op, conv, got, want), want), want


def _alternatives(group: str, op: str, conv: Convention) -> list[list[Change]]:
    """Per thing the declaration could have wrong (each convention field that applies to the
    op, and its Jacobian side), the changes it can make."""
    from verify import catalogue

    dims = [[Change(f, getattr(conv, f), v) for v in catalogue.VALUES[f] if v != getattr(conv, f)]
            for f in catalogue.fields_for(group, op, conv)]
    if op in SIDES:
        dims.append([Change(SIDE, op, SIDES[op])])
    return dims


def _changes_by_size(dims: list[list[Change]]) -> Iterable[list[tuple[Change, ...]]]:
    """All combinations of changes, one list per number of things changed (1, 2, …)."""
    for k in range(1, len(dims) + 1):
        yield [combo for subset in itertools.combinations(dims, k)
               for combo in itertools.product(*subset)]


def _applied(conv: Convention, op: str, changes: tuple[Change, ...]) -> tuple[Convention, str]:
    fields_ = {c.field: c.computed for c in changes if c.field != SIDE}
    sides = [c.computed for c in changes if c.field == SIDE]
    return conv.with_(**fields_), (sides[0] if sides else op)


def _same_layout(m: _Measured, other: Convention) -> bool:
    """Whether the library takes and returns values of the same sizes under ``other``."""
    from reference import ops as catalogue

    return (catalogue.input_sizes(m.group, m.op, other) == [a.shape[1] for a in m.inputs]
            and catalogue.output_size(m.group, m.op, other) == m.got.shape[1])


def _inputs_valid_under(m: _Measured, other: Convention) -> bool:
    """Whether the harness's inputs, read as floats under ``other``, are still inputs of the op:
    every change permutes tangents and quaternions, except another Sim(3) matrix form, in which
    a [R t; 0 s⁻¹] matrix is no [sR t; 0 1] one (and the other way round)."""
    from reference import ops as catalogue

    return not (m.group == "Sim3" and other.sim3_matrix != m.convention.sim3_matrix
                and other.rotation_form == "matrix"
                and "element" in catalogue.op(m.group, m.op).inputs)


def _fit(m: _Measured, changes: tuple[Change, ...], worst: int, client, n: int,
         seed: int) -> Fit | None:
    """A ``Fit`` when the outputs agree with the reference under ``changes``, else None."""
    conv, op = _applied(m.convention, m.op, changes)
    if not _same_layout(m, conv):
        return None
    inputs, got = m.inputs, m.got
    try:
        if not _inputs_valid_under(m, conv):
            inputs = _draw(m.group, m.op, conv, n, seed)
            res = client.call(m.group, m.op, inputs, DTYPE)
            if not res.ok:
                return None
            got = np.asarray(res.output, np.float64)
        errs, want = _errors(m.group, op, conv, inputs, got)
    except Exception:  # noqa: BLE001 - a diagnosis only: a change the reference cannot evaluate
        return None
    if not np.max(errs) <= TOLERANCE:
        return None
    return Fit(changes, conv, op, float(np.max(errs)), _point(inputs, got, want, worst))


def _diagnose(m: _Measured, worst: int, client, n: int, seed: int) -> list[Fit]:
    """The smallest sets of changes under which the outputs fit (empty when none does)."""
    for candidates in _changes_by_size(_alternatives(m.group, m.op, m.convention)):
        fits = [f for f in (_fit(m, c, worst, client, n, seed) for c in candidates) if f]
        if fits:
            return fits
    return []


def _measure_op(client, group: str, op: str, conv: Convention, n: int,
                seed: int) -> OpConformance:
    from verify import catalogue

    declared = {f: getattr(conv, f) for f in catalogue.fields_for(group, op, conv)}
    inputs = _draw(group, op, conv, n, seed)
    res = client.call(group, op, inputs, DTYPE)
    if not res.ok:
        return OpConformance(group, op, declared, "failed", failure_kind=res.kind,
                             failure=res.failure)
    m = _Measured(group, op, conv, inputs, np.asarray(res.output, np.float64))
    errs, want = _errors(group, op, conv, inputs, m.got)
    error = float(np.max(errs))
    result = OpConformance(group, op, declared, "conforms", error,
                           int(np.sum(~np.all(np.isfinite(m.got), axis=1))))
    if error <= TOLERANCE:
        return result
    worst = int(np.argmax(errs))
    result.status, result.worst = "disagrees", _point(inputs, m.got, want, worst)
    result.fits = _diagnose(m, worst, client, n, seed)
    return result


def _selected(info, groups, ops) -> list[tuple[str, str]]:
    """The (group, op) pairs the target offers, group by group in catalogue order, kept by
    ``groups`` and by ``ops`` (names, or (group, op) pairs)."""
    from reference import ops as catalogue

    kept = [(g, o) for (g, o) in catalogue.OPS if (g, o) in info.ops
            and (not groups or g in groups) and (not ops or o in ops or (g, o) in ops)]
    return sorted(kept, key=lambda key: list(catalogue.GROUPS).index(key[0]))


def _start(spec: str, python: str | None, timeout: float):
    from verify.errors import UserError
    from verify.worker.client import WorkerClient

    try:
        return WorkerClient.for_target(spec, python=python, timeout=timeout)
    except ValueError as exc:
        if python is None:
            raise
        raise UserError(f"--python: {exc}") from None  # a driver is a program, not Python


def check_conformance(spec: str, *, groups: Sequence[str] | None = None,
                      ops: Sequence | None = None, n: int = 4, seed: int = 7,
                      python: str | None = None, timeout: float = 60.0,
                      strict: bool = False) -> Conformance:
    """Every op ``spec`` offers (or those of ``groups``/``ops``), measured against the
    reference in its declared convention and diagnosed where it disagrees. ``strict`` (the
    command): a requested group or op the target does not offer is a UserError."""
    from verify.errors import UserError
    from verify.runner import check_offered

    with _start(spec, python, timeout) as client:
        info = client.info
        if DTYPE not in info.dtypes:
            raise UserError(f"target {info.name} does not support {DTYPE} (it supports "
                            f"{', '.join(info.dtypes)}); the convention check runs in {DTYPE}")
        if strict:
            check_offered(info, groups, ops, None)
        out = Conformance(info.name, info.version, info.convention, n, seed)
        for group, op in _selected(info, groups, ops):
            out.ops.append(_measure_op(client, group, op, info.convention, n, seed))
    return out


def check_conventions(spec: str, *, n: int = 4, seed: int = 7, ops=None,
                      timeout: float = 60.0) -> list[Mismatch]:
    """Mismatches between ``spec``'s outputs and the reference in its declared convention
    (``ops``: op names or (group, op) pairs to keep; default every op offered)."""
    return check_conformance(spec, ops=ops, n=n, seed=seed, timeout=timeout).mismatches()


# --- output ----------------------------------------------------------------------------------


def _g(x: float | None) -> str:
    return "not finite" if x is None or not math.isfinite(x) else f"{x:.3g}"


def _point_dict(p: Point | None) -> dict | None:
    if p is None:
        return None
    return {"inputs": [list(a) for a in p.inputs], "library": list(p.library),
            "reference": list(p.reference)}


def _fit_dict(f: Fit) -> dict:
    return {"changes": [{"field": c.field, "declared": c.declared, "computed": c.computed}
                        for c in f.changes],
            "convention": f.convention.to_dict(), "op": f.op, "error": f.error,
            "point": _point_dict(f.point)}


def _op_dict(o: OpConformance) -> dict:
    return {"group": o.group, "op": o.op, "fields": dict(o.fields), "status": o.status,
            "error": o.error, "nonfinite_points": o.nonfinite_points,
            "failure": None if o.failure_kind is None else {"kind": o.failure_kind,
                                                             "message": o.failure},
            "summary": o.summary(), "worst": _point_dict(o.worst),
            "fits": [_fit_dict(f) for f in o.fits]}


def to_dict(result: Conformance) -> dict:
    """The result as plain data (``verify.jsonout.dumps`` makes it strict JSON)."""
    return {"format": FORMAT, "version": VERSION,
            "target": {"name": result.target, "version": result.version},
            "convention": result.convention.to_dict(), "dtype": DTYPE,
            "points": result.points, "seed": result.seed, "tolerance": TOLERANCE,
            "passed": result.passed, "counts": result.counts(),
            "ops": [_op_dict(o) for o in result.ops]}


def _table(result: Conformance) -> list[str]:
    rows = [(o.name, ", ".join(f"{k}={v}" for k, v in o.fields.items()) or "–",
             "–" if o.status == "failed" else _g(o.error), o.verdict()) for o in result.ops]
    header = ("op", "fields that apply (declared)", "rel. error", "verdict")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(3)]
    return ["  ".join(c.ljust(w) for c, w in zip(r, widths)) + "  " + r[3]
            for r in [header, *rows]]


def _aligned(pairs: list[tuple[str, str]]) -> list[str]:
    width = max(len(k) for k, _ in pairs)
    return [f"    {k.ljust(width)}  {v}" for k, v in pairs]


def _inputs(p: Point, layout: str = "") -> list[tuple[str, str]]:
    names = ([f"input {i + 1}" for i in range(len(p.inputs))] if len(p.inputs) > 1
             else ["input"])
    return [(f"{name}{layout}", ", ".join(a)) for name, a in zip(names, p.inputs)]


def _declared_label(f: Fit) -> str:
    """The declared values the fit changes: ``tangent_order=rho_phi``, or ``jl``."""
    return ", ".join(c.declared if c.field == SIDE else f"{c.field}={c.declared}"
                     for c in f.changes)


def _evidence(o: OpConformance, f: Fit) -> list[tuple[str, str]]:
    """One input with the library's output and the reference's under the declared convention
    and under the fit (the same point laid out in both, when the fit reads other floats)."""
    assert o.worst is not None
    declared = f"reference, declared {_declared_label(f)}"
    fitting = f"reference, {f.label()}"
    if f.point.inputs == o.worst.inputs:
        return [*_inputs(o.worst), ("library", ", ".join(o.worst.library)),
                (declared, ", ".join(o.worst.reference)), (fitting, ", ".join(f.point.reference))]
    return [*_inputs(o.worst, ", declared layout"), ("library", ", ".join(o.worst.library)),
            (declared, ", ".join(o.worst.reference)),
            *_inputs(f.point, f", {f.label()} layout"), ("library", ", ".join(f.point.library)),
            (fitting, ", ".join(f.point.reference))]


def _fit_lines(o: OpConformance, f: Fit, first: bool) -> list[str]:
    head = f"{o.name}: " if first else f"{o.name}, or: "
    return [head + "; ".join(map(str, f.changes)),
            f"  max relative error {_g(o.error)} under the declared convention, {_g(f.error)} "
            f"under {f.label()}; at one input:", *_aligned(_evidence(o, f))]


def _details(o: OpConformance) -> list[str]:
    """What disagrees and the evidence, or why the op failed."""
    if o.status == "failed":
        first, *rest = o.summary().splitlines()
        return [first, *(f"    {line}" for line in rest)]
    if not o.fits:
        assert o.worst is not None
        return [o.summary(), "  at one input:",
                *_aligned([*_inputs(o.worst), ("library", ", ".join(o.worst.library)),
                           ("reference, declared", ", ".join(o.worst.reference))])]
    return [line for i, f in enumerate(o.fits) for line in _fit_lines(o, f, i == 0)]


def render(result: Conformance) -> str:
    """The text ``lieverify conformance`` prints."""
    c = result.counts()
    lines = [f"{result.target} {result.version}: declared convention {result.convention.key()}",
             f"Each op offered, run in {DTYPE} at {result.points} generic points (medium regime, "
             f"seed {result.seed}), against the reference in the declared convention: max "
             f"relative error (a wrong convention is an O(1) error; tolerance {TOLERANCE:g}).",
             "", *_table(result)]
    for o in result.ops:
        if o.status != "conforms":
            lines += ["", *_details(o)]
    ops = f"{len(result.ops)} op" + ("" if len(result.ops) == 1 else "s")
    lines += ["", f"{ops}: {c['conforms']} conform, {c['disagrees']} disagree, "
                  f"{c['failed']} failed"]
    return "\n".join(lines) + "\n"
