"""Does a target's declared convention match what it computes? A check at generic points.

``check_conventions(spec)`` runs every op the target offers, in float64, at a few points of the
``medium`` regime (θ well inside (0, π); translations of order one and 1e-2 ≤ |λ| ≤ 20 first,
where the draw has such points: ``_generic_rows``), and compares with the reference in the
declared convention. A wrong convention shows as an O(1) error, not as a rounding error, so the
tolerance is loose (1e-6 relative). For each mismatch it also tries every other convention and
the other Jacobian side, and names those that would fit, so a wrongly declared adapter fails
with a diagnosis instead of showing up as a huge "error".
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, fields

import numpy as np

from reference import conventions as cv
from reference.conventions import Convention

TOLERANCE = 1e-6
SIDES = {"jl": "jr", "jr": "jl", "jl_inv": "jr_inv", "jr_inv": "jl_inv"}

GENERIC_TRANSLATION = "t_unit"
GENERIC_LAMBDA = (1e-2, 20.0)
"""Besides a ``medium`` angle, what makes a point generic: a translation of order one and, in
Sim(3), a scale λ far enough from 0 that the two matrix forms differ by O(1), not by O(λ)."""


@dataclass
class Mismatch:
    group: str
    op: str
    error: float  # max normwise relative error over the points, against the declared convention
    fits: list[str]  # other conventions / ops under which the outputs agree with the reference
    message: str

    def __str__(self) -> str:
        return self.message


def _all_conventions() -> list[Convention]:
    values = [cv.TANGENT_ORDERS, cv.QUATERNION_ORDERS, cv.SIM3_MATRICES, cv.ROTATION_FORMS]
    names = [f.name for f in fields(Convention)]
    return [Convention(**dict(zip(names, combo))) for combo in itertools.product(*values)]


def _double_cover(group: str, op: str, conv: Convention, got: np.ndarray,
                  want: np.ndarray) -> np.ndarray:
    """``got`` with each quaternion turned to the sign of ``want``'s (q and −q are one
    rotation) and, for SO(3)/S³ Log, each other-branch output φ(1 − 2π/θ) mapped back to φ, so
    that only a wrong convention, not the double cover, shows as a mismatch."""
    from reference import ops as catalogue

    kind = catalogue.op(group, op).output
    out = np.array(got, np.float64, copy=True)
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


def _relerr(got: np.ndarray, want: np.ndarray) -> float:
    num = np.linalg.norm(got - want, axis=1)
    den = np.maximum(np.linalg.norm(want, axis=1), np.finfo(np.float64).tiny)
    err = num / den
    return float(np.max(err)) if np.all(np.isfinite(err)) else float("inf")


def _generic_rows(group: str, regimes, labels: dict, tangents: np.ndarray, n: int) -> np.ndarray:
    """Up to ``n`` rows of a draw with a ``medium`` angle, in draw order: first those whose λ
    is generic too (Sim(3)), then those whose translation is; the first ``n`` rows when no
    angle is medium."""
    medium = np.flatnonzero(np.asarray(regimes) == "medium")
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
    """The rounded reference Exp of ``source``'s tangents at ``rows``; zeros elsewhere (rows
    that are drawn but not used: a subnormal θ alone can take the reference seconds)."""
    from reference import ops as catalogue

    c = source.case
    tangents = source.inputs[0]
    out = np.zeros((len(tangents), catalogue.output_size(c.group, "exp", c.convention)),
                   np.dtype(c.dtype))
    out[rows] = _reference(c.group, "exp", [tangents[rows]], c.convention)
    return out


def _points(case, n: int, seed: int) -> list[np.ndarray]:
    """``n`` generic points of ``case`` (``_generic_rows``), drawn as the harness draws them."""
    from verify.sampling.inputs import assemble, sample, sources

    total = max(4 * n, 64)
    src = sources(case, total, seed)
    if not src:  # tangent inputs only: nothing to exponentiate
        s = sample(case, total, seed)
        rows = _generic_rows(case.group, s.regimes, s.labels, s.inputs[0], n)
    else:  # the op's regimes are its first element's: Exp only where they will be used
        first = src[0]
        rows = _generic_rows(first.case.group, first.regimes, first.labels, first.inputs[0], n)
        s = assemble(case, total, seed, [_exp_at(x, rows) for x in src], src)
    return [a[rows] for a in s.inputs]


def _reference(group, op, inputs, convention):
    from reference.precise import evaluate

    return evaluate(group, op, inputs, convention, dtype="float64").rounded


def check_conventions(spec: str, *, n: int = 4, seed: int = 7, ops=None,
                      timeout: float = 60.0) -> list[Mismatch]:
    """Mismatches between ``spec``'s outputs and the reference in its declared convention."""
    from reference import ops as catalogue
    from verify.sampling.sampleset import Case
    from verify.worker.client import WorkerClient

    out: list[Mismatch] = []
    with WorkerClient.for_target(spec, timeout=timeout) as client:
        info = client.info
        conv = info.convention
        for group, op in info.ops:
            if ops and (group, op) not in ops and op not in ops:
                continue
            case = Case(group, op, "float64", conv)
            inputs = _points(case, n, seed)
            res = client.call(group, op, inputs, "float64")
            if not res.ok:
                out.append(Mismatch(group, op, float("inf"), [],
                                    f"{info.name} {group}.{op}: {res.kind}: {res.failure}"))
                continue
            got = np.asarray(res.output, np.float64)
            want = _reference(group, op, inputs, conv)
            err = _relerr(_double_cover(group, op, conv, got, want), want)
            if err <= TOLERANCE:
                continue
            fits = []
            for other in _all_conventions():
                if other == conv:
                    continue
                try:
                    if catalogue.input_sizes(group, op, other) != [a.shape[1] for a in inputs] \
                            or catalogue.output_size(group, op, other) != got.shape[1]:
                        continue
                    # Same raw inputs reinterpreted under `other`: only meaningful where the
                    # input layout does not change; elements are re-drawn in `other`.
                    alt_inputs = _points(Case(group, op, "float64", other), n, seed)
                    alt = client.call(group, op, alt_inputs, "float64")
                    if alt.ok and _relerr(np.asarray(alt.output, np.float64),
                                          _reference(group, op, alt_inputs, other)) <= TOLERANCE:
                        fits.append(other.key())
                except Exception:  # noqa: BLE001 - a diagnosis only
                    continue
            if op in SIDES and _relerr(got, _reference(group, SIDES[op], inputs, conv)) \
                    <= TOLERANCE:
                fits.append(f"op {SIDES[op]} (the other Jacobian side)")
            hint = f"; it would fit {', '.join(fits)}" if fits else ""
            out.append(Mismatch(
                group, op, err, fits,
                f"{info.name} {group}.{op}: relative error {err:.3g} at generic points against "
                f"the reference in its declared convention {conv.key()}{hint}"))
    return out
