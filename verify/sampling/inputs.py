"""Inputs for every (group, op) of ``reference.ops``.

Tangents are drawn directly. Elements and quaternions are the correctly rounded reference Exp of
drawn tangents (``Truth.rounded`` of ``(group, "exp")``), so an element input is as close to
the group as the dtype allows. Points carry the translation scales.

Building a sample set is two steps so that the reference Exp can be cached like any other
reference value: ``sources(case, n, seed)`` gives the tangent sample sets whose Exp become
element or quaternion inputs, and ``assemble(case, n, seed, rounded)`` builds the op's inputs
from their rounded Exp values. ``sample`` does both with a given Exp function.

All ops of a group with element inputs draw their (first) elements from one stream, so log,
adjoint, inverse, act, compose and to_quaternion see the same hard elements and the reference
Exp behind them is computed (and cached) once; compose's second element is a second,
independent draw, shuffled so that pairs mix regimes.

The ops of two nearby elements (``OFFSET_OPS``: ⊖, interpolate, slerp) take their second
element as an offset of the first: the reference Exp of a tangent whose Exp is X · Exp(δ),
δ drawn over every angle regime (so X and Y are equal, 1e-300 … 1e-2 apart, far apart, a
half-turn apart, or for S³ nearly antipodal) and X over the principal ones (far from the
identity too). That tangent is computed in float64 by the exemplary
(``offset_tangents``), so X⁻¹Y is Exp(δ) only to about an ulp of X; the point's regime is that
of the angle X⁻¹Y really has (``offset_angles``, for S³ the quaternion's own angle in
[0, 2π], so −q₀ is ``near_2pi``). The scalar t (interpolate, slerp) is drawn over
``T_DRAWS``: 0, 1, tiny, inside (0, 1) and outside [0, 1], shuffled. from_axis_angle's axis
is a unit axis drawn as the rotations' are (uniform, on and next to the coordinate axes) and its
angle a signed angle over every angle regime, which is the point's regime.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from reference import euler, ops
from reference.conventions import NOTE, Convention
from verify.sampling import draws
from verify.sampling import regimes as rg
from verify.sampling.sampleset import Case, SampleSet

SAMPLER_VERSION = 1
"""Bump when the same (case, n, seed) would draw different inputs: it is part of every spec."""

ROTATION_DIM = {"SO2": 1, "SE2": 1, "SO3": 3, "SE3": 3, "Sim3": 3, "S3": 3}

OFFSET_OPS = frozenset({"rminus", "lminus", "interpolate", "slerp"})
"""Ops whose second element is drawn near the first (see the module docstring)."""

T_DRAWS = (("t=0", 0.05), ("t=1", 0.05), ("t tiny", 0.1), ("t in (0,1)", 0.6),
           ("t outside [0,1]", 0.2))
"""The scalar t of interpolate and slerp: its bands and their shares of the sample. "tiny" is
log-uniform on [1e-16, 1e-3]; "outside" is uniform on [−1, 0) and (1, 2] (extrapolation)."""


@dataclass(frozen=True)
class Role:
    """What one input of an operation is made from: a tangent draw over ``regimes``, whose
    reference Exp in ``exp_group`` is taken when ``exp_group`` is set."""

    name: str
    regimes: tuple[rg.Regime, ...]
    exp_group: str | None = None
    shuffle: bool = False
    offset: bool = False
    """The element is X · Exp(δ) for the first element X, δ drawn over ``regimes``."""
    source_op: str = "exp"
    """The op of ``exp_group`` whose reference value is the element: Exp of a tangent draw, or
    from_euler_<seq> of an Euler-angle draw (to_euler's rotations)."""


_ALL = rg.ANGLE_REGIMES
_PRINCIPAL = tuple(r for r in rg.ANGLE_REGIMES if r.name in rg.PRINCIPAL)


def roles(case: Case) -> list[Role | str]:
    """One entry per input kind of the op: a Role, or ``"point"``."""
    out: list[Role | str] = []
    n_elements = 0
    for kind in case.spec.inputs:
        if kind == "tangent":
            out.append(Role("tangent", _ALL))
        elif kind == "element" and case.op.startswith("to_euler_"):
            out.append(Role("euler.element", rg.EULER_ROTATIONS, "SO3",
                            source_op="from_euler_" + case.op[len("to_euler_"):]))
            n_elements += 1
        elif kind == "element" and n_elements == 1 and case.op in OFFSET_OPS:
            out.append(Role("offset", _ALL, case.group, offset=True))
            n_elements += 1
        elif kind == "element":
            # the second element of compose is shuffled so that pairs mix regimes
            out.append(Role(f"element.{n_elements}", _PRINCIPAL, case.group, n_elements > 0))
            n_elements += 1
        elif kind == "quaternion":
            # both hemispheres: q and −q are the same rotation and both are valid inputs
            out.append(Role("quaternion", _ALL, "S3"))
        elif kind in ("point", "scalar", "axis", "angle", "euler"):
            out.append(kind)
        else:  # pragma: no cover - the catalogue has no other input kind
            raise ValueError(f"{case}: no sampler for input kind {kind!r}")
    return out


def needs_reference(case: Case) -> bool:
    """Whether some input of the op is made by the reference Exp (elements, quaternions)."""
    return any(isinstance(r, Role) and r.exp_group is not None for r in roles(case))


def default_count(group: str, op: str) -> int:
    """Points per (group, op) in the standard corpus: the regime weights of its first input,
    which give ≥ 20 points per decade of θ from 1e-12 up and every regime."""
    first = roles(Case(group, op))[0]
    regimes = (first.regimes if isinstance(first, Role)
               else rg.EULER_REGIMES if first == "euler" else _ALL)
    return sum(r.weight for r in regimes)


def _rng(seed: int, *path: str) -> np.random.Generator:
    key = tuple(zlib.crc32(p.encode()) for p in path)
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def _layout(group: str, rot: np.ndarray, rho: np.ndarray | None, lam: np.ndarray | None,
            convention: Convention) -> np.ndarray:
    if rho is None:
        parts = [rot]
    elif convention.tangent_order == "phi_rho":
        parts = [rot, rho]
    else:
        parts = [rho, rot]
    if lam is not None:
        parts.append(lam)  # λ is last in both orders
    return np.concatenate(parts, axis=1)


def rotation_part(group: str, tangents: np.ndarray, convention: Convention = NOTE) -> np.ndarray:
    """The rotation columns (φ, or θ in the plane) of tangents laid out in ``convention``."""
    d = ROTATION_DIM[group]
    if group in ("SE2", "SE3", "Sim3") and convention.tangent_order == "rho_phi":
        t = ops.group(group).space_dim
        return tangents[:, t:t + d]
    return tangents[:, :d]


@dataclass(frozen=True)
class TangentDraw:
    values: np.ndarray  # (n, dof), of the dtype
    theta: np.ndarray
    labels: dict[str, np.ndarray]


def draw_tangents(group: str, n: int, seed: int, role: Role, dtype: str = "float64",
                  convention: Convention = NOTE, *, stream: str | None = None) -> TangentDraw:
    """``n`` tangents of ``group`` for ``role``: the rotation part over the role's regimes,
    translations over TRANSLATION_RANGE, λ over LAMBDA_REGIMES; seeded by (seed, stream, role)."""
    rng = _rng(seed, stream or group, role.name)
    g = ops.group(group)
    rot = draws.rotations(rng, n, dtype, ROTATION_DIM[group], role.regimes)
    labels = {"angle": rot.labels}
    rho = lam = None
    if group in ("SE2", "SE3", "Sim3"):
        t = draws.scaled_vectors(rng, n, dtype, g.space_dim)
        rho, labels["translation"] = t.values, t.labels
    if group == "Sim3":
        lv = draws.lambdas(rng, n, dtype)
        lam, labels["lambda"] = lv.values, lv.labels
    values = _layout(group, rot.values, rho, lam, convention).astype(dtype)
    theta = rot.theta
    if role.shuffle:
        p = rng.permutation(n)
        values, theta = values[p], theta[p]
        labels = {k: v[p] for k, v in labels.items()}
    return TangentDraw(values, theta, labels)


def _spec(case: Case, n: int, seed: int, what: str) -> dict[str, object]:
    return {"sampler": SAMPLER_VERSION, "what": what, "group": case.group, "op": case.op,
            "n": n, "seed": seed}


def sources(case: Case, n: int, seed: int = 0) -> list[SampleSet]:
    """The tangent sample sets (cases ``(exp_group, "exp")``) whose reference Exp, rounded to the
    dtype, become the op's element and quaternion inputs, in input order."""
    out = []
    first: TangentDraw | None = None
    for role in roles(case):
        if isinstance(role, Role) and role.source_op != "exp":
            seq = euler.sequence(role.source_op[len("from_euler_"):])
            e = draws.euler_angles(_rng(seed, case.group, role.source_op), n, case.dtype, seq,
                                   role.regimes)
            spec = {"sampler": SAMPLER_VERSION, "what": "source", "stream": role.source_op,
                    "role": role.name, "n": n, "seed": seed}
            out.append(SampleSet(Case(role.exp_group, role.source_op, case.dtype,
                                      case.convention), (e.values.astype(case.dtype),),
                                 e.labels,
                                 {"euler": e.labels}, e.theta, seed, spec))
            continue
        if isinstance(role, Role) and role.exp_group is not None:
            exp_case = Case(role.exp_group, "exp", case.dtype, case.convention)
            d = draw_tangents(role.exp_group, n, seed, role, case.dtype, case.convention,
                              stream=case.group)
            if role.offset:
                assert first is not None  # roles() puts the offset second
                values = offset_tangents(case.group, first.values, d.values, case.convention)
                values = values.astype(case.dtype)
                theta = offset_angles(case.group, first.values, values, case.convention)
                labels = {**d.labels, "angle": rg.classify(theta, case.dtype)}
                d = TangentDraw(values, theta, labels)
            first = first or d
            # no op in the spec: every op of the group shares this draw, and its Exp
            spec = {"sampler": SAMPLER_VERSION, "what": "source", "stream": case.group,
                    "role": role.name, "n": n, "seed": seed}
            out.append(SampleSet(exp_case, (d.values,), d.labels["angle"], d.labels, d.theta,
                                 seed, spec))
    return out


def _to_note(group: str, tau: np.ndarray, convention: Convention) -> np.ndarray:
    rot = rotation_part(group, tau, convention)
    if group not in ("SE2", "SE3", "Sim3"):
        return rot
    d, t = ROTATION_DIM[group], ops.group(group).space_dim
    rho = tau[:, :t] if convention.tangent_order == "rho_phi" else tau[:, d:d + t]
    lam = tau[:, d + t:] if group == "Sim3" else None
    return _layout(group, rot, rho, lam, NOTE)


def _from_note(group: str, tau: np.ndarray, convention: Convention) -> np.ndarray:
    if group not in ("SE2", "SE3", "Sim3"):
        return tau
    d, t = ROTATION_DIM[group], ops.group(group).space_dim
    lam = tau[:, d + t:] if group == "Sim3" else None
    return _layout(group, tau[:, :d], tau[:, d:d + t], lam, convention)


def _s3_full_log(q: np.ndarray) -> np.ndarray:
    """The rotation vector of q itself (angle 2·atan2(‖v‖, w) ∈ [0, 2π], no w ≥ 0 flip): its
    S³ Exp is q, not −q."""
    v = q[:, 1:]
    s = np.linalg.norm(v, axis=1)
    theta = 2 * np.arctan2(s, q[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        phi = np.where(s[:, None] > 0, v * (theta / np.where(s > 0, s, 1))[:, None], 0.0)
    phi[(s == 0) & (q[:, 0] < 0), 0] = 2 * np.pi  # exactly −1: a full turn about x
    return phi


def _exemplary(group: str):
    from verify.exemplary import s3, se2, se3, sim3, so2, so3

    return {"SO2": so2, "SE2": se2, "SO3": so3, "SE3": se3, "Sim3": sim3, "S3": s3}[group]


def offset_tangents(group: str, tau: np.ndarray, delta: np.ndarray,
                    convention: Convention = NOTE) -> np.ndarray:
    """Tangents whose Exp is Exp(τ) · Exp(δ), in float64 by the exemplary (to about an ulp):
    for S³ the quaternion's own rotation vector, so Exp(τ)·Exp(δ) keeps its sign; τ itself
    where δ = 0."""
    ex = _exemplary(group)
    t0 = _to_note(group, np.asarray(tau, np.float64), convention)
    dn = _to_note(group, np.asarray(delta, np.float64), convention)
    with np.errstate(all="ignore"):
        y = ex.compose(ex.exp(t0), ex.exp(dn))
        out = _s3_full_log(y) if group == "S3" else ex.log(y)
    out = _from_note(group, out, convention)
    same = ~np.any(np.asarray(delta) != 0, axis=1)  # δ = 0: Y = X exactly, not a round trip
    out[same] = np.asarray(tau, np.float64)[same]
    return out


def offset_angles(group: str, tau: np.ndarray, tau_y: np.ndarray,
                  convention: Convention = NOTE) -> np.ndarray:
    """The rotation angle of Exp(τ)⁻¹ Exp(τ_y) in float64 by the exemplary (for S³ in
    [0, 2π]: the quaternion's own angle): what the regime of an offset point is read from."""
    ex = _exemplary(group)
    a = ex.exp(_to_note(group, np.asarray(tau, np.float64), convention))
    b = ex.exp(_to_note(group, np.asarray(tau_y, np.float64), convention))
    with np.errstate(all="ignore"):
        d = ex.compose(ex.inverse(a), b)
        tangent = _s3_full_log(d) if group == "S3" else ex.log(d)
    rot = tangent[:, :ROTATION_DIM[group]]
    return np.abs(rot[:, 0]) if rot.shape[1] == 1 else draws.norms(rot)


def _draw_t(rng: np.random.Generator, n: int, dtype: str) -> tuple[np.ndarray, np.ndarray]:
    """n values of t over ``T_DRAWS`` (shuffled) and their band names."""
    counts = rg._split(n, tuple(f for _, f in T_DRAWS))
    zero, one, tiny, inside, outside = counts
    below, above = rg._split(outside, (0.5, 0.5))
    values = np.concatenate([
        np.zeros(zero), np.ones(one), rg.stratified_log(rng, tiny, 1e-16, 1e-3),
        rg.stratified_uniform(rng, inside, 0.0, 1.0),
        -rg.stratified_uniform(rng, below, 0.0, 1.0),
        1 + rg.stratified_uniform(rng, above, 0.0, 1.0),
    ])
    names = np.concatenate([np.full(c, name, dtype="<U15") for (name, _), c in
                            zip(T_DRAWS, counts)])
    order = rng.permutation(n)
    return rg.round_to(values, dtype)[order], names[order]


def assemble(case: Case, n: int, seed: int, rounded: Sequence[np.ndarray],
             source_sets: Sequence[SampleSet] | None = None) -> SampleSet:
    """The op's sample set, given the rounded reference Exp of each of ``sources(case, n,
    seed)`` (pass ``source_sets`` when already built, to skip redrawing them)."""
    src = list(source_sets) if source_sets is not None else sources(case, n, seed)
    if len(rounded) != len(src):
        raise ValueError(f"{case}: {len(rounded)} Exp results for {len(src)} sources")
    dt = np.dtype(case.dtype)
    inputs: list[np.ndarray] = []
    labels: dict[str, np.ndarray] = {}
    theta = None
    it = iter(zip(src, rounded))
    offset = None
    for role in roles(case):
        if role == "point":
            rng = _rng(seed, case.group, "point")
            p = draws.scaled_vectors(rng, n, case.dtype, ops.group(case.group).space_dim)
            inputs.append(p.values.astype(dt))
            labels["point"] = p.labels
            continue
        if role == "scalar":
            t, names = _draw_t(_rng(seed, case.group, case.op, "scalar"), n, case.dtype)
            inputs.append(t.reshape(n, 1).astype(dt))
            labels["t"] = names
            continue
        if role == "axis":  # unit axes as the rotations draw them, rounded to the dtype
            u = draws.axes(_rng(seed, case.group, "axis"), n, 3)
            inputs.append(u.astype(dt))
            continue
        if role == "euler":  # angle triples of the op's sequence over the Euler regimes
            seq = euler.sequence_of_op(case.op)
            e = draws.euler_angles(_rng(seed, case.group, case.op, "euler"), n, case.dtype, seq,
                                   rg.EULER_REGIMES)
            inputs.append(e.values.astype(dt))
            labels["euler"], theta = e.labels, e.theta
            continue
        if role == "angle":  # signed angles over every angle regime: the op's regimes
            a = draws.rotations(_rng(seed, case.group, "angle"), n, case.dtype, 1, _ALL)
            inputs.append(a.values.astype(dt))
            labels["angle"], theta = a.labels, a.theta
            continue
        assert isinstance(role, Role)
        if role.exp_group is None:
            d = draw_tangents(case.group, n, seed, role, case.dtype, case.convention)
            value, these, th = d.values, d.labels, d.theta
        else:
            s, value = next(it)
            value = np.asarray(value)
            if value.dtype != dt:
                raise ValueError(f"{case}: Exp results are {value.dtype}, expected {dt}")
            these, th = dict(s.labels), s.theta
            if role.source_op != "exp":  # to_euler: its rotations at the lock exactly on it
                value = _exactly_at_lock(role.source_op, value, these["euler"] == "at_lock")
                th = np.where(these["euler"] == "at_lock", 0.0, th)
            if role.offset:
                offset = (these["angle"], th)
        suffix = "" if not any(k.startswith("angle") for k in labels) else ".1"
        labels.update({k + suffix: v for k, v in these.items()})
        theta = th if theta is None else theta
        inputs.append(np.ascontiguousarray(value, dtype=dt))
    spec = {**_spec(case, n, seed, "op"), "sources": [s.content_hash for s in src]}
    primary = (labels["angle"] if "angle" in labels
               else labels["euler"] if "euler" in labels else labels["point"])
    if offset is not None:  # the regime of two nearby elements is their distance's
        primary, theta = offset
    return SampleSet(case, tuple(inputs), primary, labels, theta, seed, spec)


def _exactly_at_lock(source_op: str, rotations: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """The rounded rotations of Euler angles drawn at the lock, put exactly on it: the lock
    entries (``reference.euler.lock_entries``) set to 0 and ±1. A float β is never exactly
    ±π/2 or π, so the rounded R_i(α) R_j(β) R_k(γ) has entries of size cos β ≈ 6e-17 where the
    lock has zeros; those alone move, by far less than an ulp of the other entries."""
    seq = euler.sequence(source_op[len("from_euler_"):])
    zeros, (a, b) = euler.lock_entries(seq)
    out = np.array(rotations, copy=True)
    rows = np.flatnonzero(rows)
    for i, j in zeros:
        out[rows, 3 * i + j] = 0.0
    out[rows, 3 * a + b] = np.sign(out[rows, 3 * a + b])
    return out


ExpFn = Callable[[SampleSet], np.ndarray]
"""Given a tangent sample set of case (group, "exp"), the rounded reference Exp values."""


def reference_exp(source: SampleSet) -> np.ndarray:
    """The correctly rounded reference Exp (``reference.precise.evaluate``), uncached."""
    from reference.precise import evaluate

    c = source.case
    return evaluate(c.group, c.op, list(source.inputs), c.convention, dtype=c.dtype).rounded


def sample(case: Case, n: int | None = None, seed: int = 0, *, exp: ExpFn | None = None
           ) -> SampleSet:
    """The sample set of ``case``: ``n`` points (default ``default_count``), seeded by ``seed``;
    element inputs via ``exp`` (default: the uncached reference; ``verify.truth`` caches it)."""
    n = default_count(case.group, case.op) if n is None else n
    if n < 1:
        raise ValueError(f"{case}: sample size {n}; expected at least 1")
    src = sources(case, n, seed)
    exp = exp or reference_exp
    return assemble(case, n, seed, [exp(s) for s in src], src)


def from_inputs(case: Case, inputs: Sequence[np.ndarray], *, spec: dict | None = None
                ) -> SampleSet:
    """A sample set of given inputs (e.g. a user's own hard cases). Tangent-first ops get angle
    regime labels from the actual θ; others are labelled ``"input"``."""
    dt = np.dtype(case.dtype)
    arrays = tuple(np.ascontiguousarray(a, dtype=dt) for a in inputs)
    n = arrays[0].shape[0] if arrays else 0
    theta = None
    if case.spec.inputs[0] == "tangent":
        rot = rotation_part(case.group, arrays[0].astype(np.float64), case.convention)
        theta = draws.norms(rot) if rot.shape[1] > 1 else np.abs(rot[:, 0])
        regimes = rg.classify(theta, case.dtype)
    else:
        regimes = np.full(n, "input", dtype="<U9")
    return SampleSet(case, arrays, regimes, {"angle": regimes}, theta, None,
                     {"sampler": SAMPLER_VERSION, "what": "given", **(spec or {})})
