"""Does a target's declared convention match what it computes? A check at generic points.

``check_conventions(spec)`` runs every op the target offers, in float64, at a few points of the
``medium`` regime (θ well inside (0, π), translations of order one, λ moderate), and compares
with the reference in the declared convention. A wrong convention shows as an O(1) error, not
as a rounding error, so the tolerance is loose (1e-6 relative). For each mismatch it also tries
every other convention and the other Jacobian side, and names those that would fit, so a
wrongly declared adapter fails with a diagnosis instead of showing up as a huge "error".
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, fields

import numpy as np

from reference import conventions as cv
from reference.conventions import Convention

TOLERANCE = 1e-6
SIDES = {"jl": "jr", "jr": "jl", "jl_inv": "jr_inv", "jr_inv": "jl_inv"}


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


def _points(case, n: int, seed: int):
    from verify.sampling.inputs import sample

    s = sample(case, max(4 * n, 64), seed)
    pick = np.flatnonzero(s.regimes == "medium")[:n]
    if pick.size == 0:
        pick = np.arange(min(n, len(s)))
    return [a[pick] for a in s.inputs]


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
