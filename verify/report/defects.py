"""Defects: the findings of one target grouped by root cause, measured against the reference.

A finding is one (target, case, regime, class). One fault in a library's code shows as many
findings: a Jacobian coefficient that cancels shows in J_l, J_r, J_l⁻¹ and J_r⁻¹ of a group and
in two neighbouring regimes. A **defect** is one such root cause in one target; every finding
belongs to exactly one.

**Grouping** (``group_findings``). Two findings of one target and one group belong together when
their op families meet (``OP_FAMILIES``: the Jacobian family J_l, J_r, J_l⁻¹, J_r⁻¹ with the
SE(3)/Sim(3) blocks V and V⁻¹; Exp with its V), their class families are the same
(``CLASS_FAMILIES``: wrong answer, non-finite, non-principal, failure), and either their regimes
are neighbours in ``REGIME_ORDER`` (or the same) on the same side of θ = ½ — the small-angle
regimes on one side, π and 2π on the other — or their measured onsets coincide within
``ONSET_FACTOR``. The dtype does not split a defect. The groups are the connected components.

**Onset** (``measure_onset``). Along the worst finding's input direction — the rotation part φ of
a tangent input scaled to ‖φ‖ = θ, keeping the rest; for an element input (Log, J⁻¹(Log X)), the
reference Exp of the reference Log of the input, scaled the same way — the target is called
through its worker at a geometric grid of θ, then every crossing of the bound (``BOUND``: excess
error normwise / max(κ, 1) > 4 eps, or a non-finite output) is bisected in batches
(``REFINE_POINTS`` points a round) down to a few ulps of θ. The onset reads "wrong below θ ≈ …",
"above" or "between". At the worst input's φ the same is done along |λ| (Sim(3)) and along the
translation's scale ‖ρ‖ (``secondary_directions``), and the onset holds (``along``) each axis the
defect starts or ends on; where θ does not bound it but |λ| does (``lead_axis``), the scaling
and diagnosis are read along |λ|.

**Scaling** (``fit_scaling``). The least-squares slope of log error against log θ over the wrong
points: −k for a cancellation of order k, ≈ 0 for a dropped term or a returned 0 (flat near
1/eps), positive for a truncated series, ``non-finite`` for a division, ``non-principal`` for a
branch.

**Diagnosis** (``diagnose``): one of ``DIAGNOSES``, with the evidence (slope, onset, regimes,
class) that chose it. **Fix** (``suggest_fix``): what the exemplary implementation does there
(the series, its order and switch point from ``switch_table.json``, or the formula), and the
exemplary target's error at the reproducer, measured. **Severity**: score = log₁₀ of the worst
excess (in eps) × (1 + the share of the sampled points of the defect's cases it covers); ids
``<target>-<n>`` by rank within the target.

``defects(record)`` computes them from a record alone (no measurement: onset from the regimes,
no slope, no exemplary error); ``measured_defects(record)`` measures. Each finding gains
``"defect"``: its defect's id.
"""

from __future__ import annotations

import math
import re
from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from verify.verdict import defect as verdict_defect

BOUND = verdict_defect.DEFAULT_BOUND
"""eps: excess error past which a point is wrong (the findings' threshold)."""

REGIME_ORDER = ("zero", "subnormal", "tiny", "small", "medium", "near_pi", "beyond_pi",
                "near_2pi")
"""The angle regimes in order of θ (``verify.sampling.regimes.ANGLE_REGIMES``)."""

REGIME_SPAN = {"zero": (0.0, 0.0), "subnormal": (5e-324, 2.2250738585072014e-308),
               "tiny": (2.2250738585072014e-308, 1e-8), "small": (1e-8, 1e-2),
               "medium": (1e-2, math.pi - 1e-2), "near_pi": (math.pi - 1e-2, math.pi + 1e-2),
               "beyond_pi": (math.pi + 1e-2, 4 * math.pi),
               "near_2pi": (2 * math.pi - 1e-2, 2 * math.pi + 1e-2)}
"""θ range of each regime (the sampler's definitions)."""

SMALL_SIDE = 0.5
"""Regimes are neighbours only on one side of this θ: a small-angle fault and a fault near π
are different code paths even in adjacent regimes."""

ONSET_FACTOR = 4.0
"""Measured onsets within this factor (either way) name one switch or one cancellation."""

OP_FAMILIES = {"exp": ("exp",), "V": ("exp", "jacobian"), "jl": ("jacobian",),
               "jr": ("jacobian",), "jl_inv": ("jacobian",), "jr_inv": ("jacobian",),
               "V_inv": ("jacobian",), "log": ("log",), "jl_inv_log": ("log", "jacobian"),
               "jr_inv_log": ("log", "jacobian")}
OP_FAMILIES.update({op: (op.rsplit("_", 1)[0],) for seq in ("xyz", "xzy", "yxz", "yzx", "zxy",
                                                           "zyx", "xyx", "xzx", "yxy", "yzy",
                                                           "zxz", "zyz")
                    for op in (f"from_euler_{seq}", f"to_euler_{seq}")})
"""The code paths an op shares; an op not listed is its own family. J⁻¹(Log X) runs a Log and
then a Jacobian inverse: it meets both families. A library's to_euler (from_euler) of the 12
sequences is one decomposition relabelled, so one family."""

LOG_OF_ELEMENT = ("log", "jl_inv_log", "jr_inv_log")
"""Ops of an element whose θ is that of the element's principal Log: their direction is the
reference Exp of the reference Log of the input, scaled (``element_log``)."""

GROUP_FAMILIES = {"SO3": "3d", "SE3": "3d", "Sim3": "3d", "SO2": "2d", "SE2": "2d", "S3": "S3"}
"""Groups whose code a library shares (SE(3) Exp calls SO(3) Exp): measured onsets that coincide
merge defects across the groups of one family."""

CLASS_FAMILIES = {"wrong answer": "wrong answer", "NaN": "non-finite", "inf": "non-finite",
                  "non-principal": "non-principal", "crash": "failure", "exception": "failure",
                  "bad output": "failure"}

DIAGNOSES = {
    "catastrophic cancellation":
        "a closed form evaluated where its terms cancel: the error grows as θ shrinks "
        "(slope −k for a cancellation of order k), with no series below",
    "switch too early":
        "the Taylor series is used up to a switch point where its truncation error already "
        "exceeds the bound: wrong just below the switch, the error growing with θ as the "
        "first omitted term, θ^2k (slope ≥ 1.5), and within the bound at smaller θ",
    "switch too late":
        "the closed form is kept below the point where it cancels, before a switch to the "
        "series: wrong just above the switch, the error growing as θ shrinks",
    "truncated series":
        "a series, or a shortcut standing for one, without a term it needs where it is used: "
        "a first-order term dropped or wrong (V taken as I or as R) puts the error in θ itself "
        "(slope ≈ 1, wrong down to θ ≈ eps), a constant one makes it flat; or too few terms "
        "over the whole range",
    "acos/asin near ±1":
        "the angle recovered by acos or asin of a value near ±1, where its derivative is "
        "infinite: Log near θ = π (or 0)",
    "division by sin θ near π":
        "a coefficient divided by sin θ or sin(θ/2) near its zero at π or 2π",
    "missing branch past π":
        "no reduction of θ past π: wrong for θ > π only",
    "flush-to-zero":
        "subnormal inputs or intermediates flushed to zero or lost to underflow",
    "non-principal branch":
        "a valid logarithm on another branch than the principal one",
    "crash":
        "the library crashed, raised or returned something of the wrong shape",
    "not through X⁻¹Y":
        "⊖ or interpolation computed from X and Y apart (Log(Y) − Log(X), a lerp of the "
        "logs): right only where X and Y commute, wrong at every distance between them",
    "gimbal lock unhandled":
        "Euler angles near or at the lock: β by asin or acos of an entry near ±1 (half the "
        "digits lost), a lock cut-off that sets γ = 0 too far from the lock, or atan2(0, 0) "
        "at the exact lock rebuilding another rotation",
    "Euler ranges or lock choice":
        "a decomposition that rebuilds the rotation but lies outside the declared canonical "
        "ranges, or is not the declared choice exactly at the lock",
    "wrong Euler decomposition":
        "the angles rebuild another rotation away from the lock (a wrong sequence, order or "
        "sign of an angle)",
}
"""The fixed list a defect's diagnosis is drawn from, with what each means."""

EULER_SPANS = {"generic": "β more than 1e-2 from the lock",
               "near_lock": "β 1e-16 … 1e-2 from the lock",
               "at_lock": "exactly at the lock", "near_identity": "every angle below 1e-2",
               "outside_range": "angles beyond the canonical ranges"}
"""What each Euler regime (``verify.sampling.regimes.EULER_REGIMES``) spans: β's distance to
the lock, the axis of those regimes."""

EULER_LOCK_REGIMES = ("near_lock", "at_lock")
"""The Euler regimes where only α ± γ is well determined."""

SATURATED = 1e-3 * 2.0**52
"""eps: an error this large (a thousandth of the value itself, in float64) has lost every digit
the slope could be read from; such points are left out of the fit when others remain."""

EARLY_SLOPE = 1.5
"""A series truncated after its θ^(2k−2) term errs as θ^(2k), k ≥ 1: a slope of log error
against log θ below this is a missing or wrong leading term instead."""

UNDERFLOW_THETA = 1e-140
"""Below this θ, θ² (and θ³) underflow in float64: an output lost below it is flush-to-zero."""

REFINE_POINTS = 3
REFINE_ROUNDS = 40
GRID_POINTS = 48
POLE_POINTS = 14


# --- grouping ----------------------------------------------------------------------------------

def op_family(op: str) -> frozenset:
    return frozenset(OP_FAMILIES.get(op, (op,)))


def class_family(cls: str) -> str:
    return CLASS_FAMILIES.get(cls, cls)


def regime_position(regime: str) -> int | None:
    return REGIME_ORDER.index(regime) if regime in REGIME_ORDER else None


def reproducer_theta(f: dict) -> float | None:
    th = (f.get("reproducer") or {}).get("theta")
    return float.fromhex(th) if isinstance(th, str) else None


def _side(f: dict) -> int:
    """0 for the small-angle side, 1 for π and beyond (by the worst θ, else by the regime)."""
    th = reproducer_theta(f)
    if th is not None:
        return int(th >= SMALL_SIDE)
    pos = regime_position(f["regime"])
    return int(pos is not None and pos >= REGIME_ORDER.index("near_pi"))


def regimes_neighbour(a: dict, b: dict) -> bool:
    """The same regime, or adjacent ones on the same side of ``SMALL_SIDE``; a case that failed
    as a whole (regime ``*``) meets every regime."""
    if "*" in (a["regime"], b["regime"]):
        return True
    pa, pb = regime_position(a["regime"]), regime_position(b["regime"])
    if pa is None or pb is None:
        return a["regime"] == b["regime"]
    return abs(pa - pb) <= 1 and _side(a) == _side(b)


def same_code_path(a: dict, b: dict) -> bool:
    return (a["target"] == b["target"] and a["group"] == b["group"]
            and class_family(a["class"]) == class_family(b["class"])
            and bool(op_family(a["op"]) & op_family(b["op"])))


def _close(a: float | None, b: float | None, factor: float) -> bool:
    if a is None or b is None or a <= 0 or b <= 0:
        return a is None and b is None
    return max(a, b) / min(a, b) <= factor


def onsets_coincide(a: Onset | None, b: Onset | None, factor: float = ONSET_FACTOR) -> bool:
    """The same side, and each measured end within ``factor`` of the other's."""
    if a is None or b is None or a.side is None or a.side != b.side:
        return False
    return _close(a.theta, b.theta, factor) and _close(a.theta_high, b.theta_high, factor)


def same_family_path(a: dict, b: dict) -> bool:
    """``same_code_path`` up to the group: groups of one ``GROUP_FAMILIES`` family."""
    return (a["target"] == b["target"]
            and GROUP_FAMILIES.get(a["group"], a["group"])
            == GROUP_FAMILIES.get(b["group"], b["group"])
            and class_family(a["class"]) == class_family(b["class"])
            and bool(op_family(a["op"]) & op_family(b["op"])))


def _components(n: int, linked: Callable[[int, int], bool]) -> list[list[int]]:
    parent = list(range(n))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            if root(i) != root(j) and linked(i, j):
                parent[root(j)] = root(i)
    groups: dict[int, list[int]] = defaultdict(list)
    for i in range(n):
        groups[root(i)].append(i)
    return sorted(groups.values(), key=lambda g: g[0])


def group_findings(findings: Sequence[dict]) -> list[list[int]]:
    """Indices of ``findings``, one list per defect (structural rules only)."""
    return _components(len(findings), lambda i, j: same_code_path(findings[i], findings[j])
                       and regimes_neighbour(findings[i], findings[j]))


def merge_by_onset(findings: Sequence[dict], groups: list[list[int]],
                   onsets: Sequence[Onset | None]) -> list[list[int]]:
    """Groups of one code path (up to the group's family) whose measured onsets
    (``onsets[k]`` for ``groups[k]``) coincide within ``ONSET_FACTOR`` become one."""
    def linked(a, b):
        fa, fb = findings[groups[a][0]], findings[groups[b][0]]
        return same_family_path(fa, fb) and onsets_coincide(onsets[a], onsets[b])

    merged = _components(len(groups), linked)
    return [sorted(i for k in m for i in groups[k]) for m in merged]


# --- the worst finding and its direction ------------------------------------------------------

def _excess(f: dict) -> float:
    r = f.get("reproducer") or {}
    for key in ("excess_eps", "error_eps"):
        if isinstance(r.get(key), (int, float)):
            return float(r[key])
    return math.inf if f["class"] in ("NaN", "inf") else 0.0


def worst_finding(findings: Sequence[dict], members: Sequence[int]) -> int:
    """The member with the largest excess error (non-finite outputs count as infinite); a
    finding with a reproducer wins over one without."""
    return max(members, key=lambda i: (bool((findings[i].get("reproducer") or {}).get("input")),
                                       _excess(findings[i]), -i))


def _norm(v: np.ndarray) -> float:
    """‖v‖ without underflow (subnormal tangents)."""
    scale = float(np.max(np.abs(v))) if v.size else 0.0
    if scale == 0 or not math.isfinite(scale):
        return scale
    return scale * float(np.linalg.norm(v / scale))


def _hexes(values) -> np.ndarray:
    return np.array([float.fromhex(h) if isinstance(h, str) else float(h) for h in values])


def element_log(f: dict, convention) -> np.ndarray | None:
    """The reference principal Log (hi + lo, in the convention's order) of a finding's element
    input, for the ops of ``LOG_OF_ELEMENT``: Log's own expected value, or for J⁻¹(Log X) the
    reference Log of the input element; None for other ops or without the values."""
    from reference.precise import evaluate

    group, op, r = f["group"], f["op"], f.get("reproducer") or {}
    if op not in LOG_OF_ELEMENT or not r.get("input"):
        return None
    if op == "log":
        hi = r.get("expected_hi")
        if not hi:
            return None
        return _hexes(hi) + _hexes(r.get("expected_lo") or ["0"] * len(hi))
    x = _hexes(r["input"][0])[None, :]
    try:
        ref = evaluate(group, "log", [x], convention, dtype=f["dtype"])
    except ValueError:
        return None
    return ref.hi[0] + ref.lo[0]


@dataclass
class Direction:
    """θ ↦ the inputs of one call: ``inputs(thetas)`` gives the arrays for the target."""

    group: str
    op: str
    dtype: str
    theta0: float
    inputs: Callable[[np.ndarray], list[np.ndarray]]
    max_theta: float
    family: str = "wrong answer"
    axis: str = "θ"
    """What the parameter is: θ = ‖φ‖, or (``secondary_directions``) |λ| or ‖ρ‖ at the worst
    input's φ; ``grid`` gives the values measured for an axis other than θ."""
    grid: np.ndarray | None = None


def direction(f: dict, convention) -> Direction | None:
    """The finding's input as a function of θ, or None where the op's input is neither a
    tangent nor an element (or the direction is degenerate)."""
    from reference import ops as catalogue
    from reference.precise import evaluate
    from verify import metrics

    group, op, dtype = f["group"], f["op"], f["dtype"]
    r = f.get("reproducer") or {}
    if not r.get("input"):
        return None
    kinds = catalogue.op(group, op).inputs
    x = [_hexes(v) for v in r["input"]]
    dt = np.dtype(dtype)
    rot = metrics.tangent_rotation_slice(group, convention)
    if kinds[0] == "tangent" and len(kinds) == 1:
        tau = x[0]
        norm = _norm(tau[rot])
        if norm == 0 or not math.isfinite(norm):
            return None
        u = tau[rot] / norm

        def tangents(thetas):
            out = np.repeat(tau[None, :], len(thetas), axis=0)
            out[:, rot] = np.asarray(thetas)[:, None] * u[None, :]
            return [out.astype(dt)]

        return Direction(group, op, dtype, norm, tangents, 4 * math.pi,
                         class_family(f["class"]))
    if op in OFFSET_OPS:
        return _offset_direction(f, x, convention)
    tau = element_log(f, convention) if len(kinds) == 1 else None
    if tau is not None:
        norm = _norm(tau[rot])
        if norm == 0 or not math.isfinite(norm):
            return None
        u = tau[rot] / norm

        def elements(thetas):
            t = np.repeat(tau[None, :], len(thetas), axis=0)
            t[:, rot] = np.asarray(thetas)[:, None] * u[None, :]
            ref = evaluate(group, "exp", [t], convention, dtype=dtype)
            return [np.asarray(ref.rounded, dt)]

        # principal angles only: up to π, and up to 2π for S³ (q and −q are two elements)
        return Direction(group, op, dtype, norm, elements,
                         2 * math.pi if group == "S3" else math.pi, class_family(f["class"]))
    return None


OFFSET_OPS = ("rminus", "lminus", "interpolate", "slerp")
"""Ops of two nearby elements (``verify.sampling.inputs.OFFSET_OPS``): their θ is the angle
between the two, the second drawn as the first times Exp(δ)."""


def _offset_direction(f: dict, x: list[np.ndarray], convention) -> Direction | None:
    """The second element moved along the geodesic from the first: input 1 = input 0 ·
    Exp(θ·u), u the direction of Log(input 0⁻¹ · input 1) (the reference ⊖, rounded; for S³
    the quaternion's own rotation vector, so −q₀ is at θ = 2π) scaled to a unit rotation part,
    translation and λ moving with it; every other input (t) kept. θ₀ is the finding's own
    angle between the two elements."""
    from reference.precise import evaluate
    from verify import metrics
    from verify.sampling.inputs import _s3_full_log

    group, dtype = f["group"], f["dtype"]
    dt = np.dtype(dtype)
    x0, x1 = x[0][None, :], x[1][None, :]
    if group == "S3":
        from verify.exemplary import s3 as ex

        q = ex.compose(ex.inverse(_quat_wxyz(x0, convention)), _quat_wxyz(x1, convention))
        delta = _s3_full_log(q)[0]
    else:
        try:
            delta = evaluate(group, "rminus", [x1, x0], convention, dtype=dtype).hi[0]
        except ValueError:
            return None
    rot = metrics.tangent_rotation_slice(group, convention)
    norm = _norm(delta[rot])
    if norm == 0 or not math.isfinite(norm):
        return None
    u = delta / norm
    rest = x[2:]

    def pairs(thetas):
        tau = np.asarray(thetas, np.float64)[:, None] * u[None, :]
        base = np.repeat(x0, len(tau), axis=0)
        moved = evaluate(group, "rplus", [base, tau], convention, dtype=dtype).rounded
        return [base.astype(dt), np.asarray(moved, dt),
                *(np.repeat(r[None, :], len(tau), axis=0).astype(dt) for r in rest)]

    return Direction(group, f["op"], dtype, norm, pairs,
                     2 * math.pi if group == "S3" else math.pi, class_family(f["class"]))


def _quat_wxyz(q: np.ndarray, convention) -> np.ndarray:
    return q if convention.quaternion_order == "wxyz" else q[:, [3, 0, 1, 2]]


LAMBDA_MAX = 20.0
"""|λ| measured up to this (s = e^20 ≈ 5e8): past it s or 1/s leaves any scale a user has."""

SCALE_SPAN = 1e16
"""‖ρ‖ measured from the worst input's value ÷ this to × this."""

AXIS_POINTS = 33


def _translation_index(group: str, convention) -> list[int]:
    from reference import ops as catalogue
    from verify import metrics

    n = catalogue.group(group).dof
    rot = range(n)[metrics.tangent_rotation_slice(group, convention)]
    return [i for i in range(n) if i not in rot and not (group == "Sim3" and i == 6)]


def secondary_directions(f: dict, convention) -> list[Direction]:
    """The other parameters a defect may start at, each at the worst input's φ: |λ| for
    Sim(3) (its sign kept), and the translation's scale ‖ρ‖ for the groups with one where the
    op's output depends on it (not V, V⁻¹). A tangent input is moved directly; a Log's element
    is the reference Exp of its reference Log moved so."""
    from reference import ops as catalogue
    from reference.precise import evaluate

    group, op, dtype = f["group"], f["op"], f["dtype"]
    if group not in ("SE2", "SE3", "Sim3"):
        return []
    r = f.get("reproducer") or {}
    kinds = catalogue.op(group, op).inputs
    if not r.get("input") or len(kinds) != 1:
        return []
    if kinds[0] == "tangent":
        tau, element = _hexes(r["input"][0]), False
    elif element_log(f, convention) is not None:
        tau, element = element_log(f, convention), True
    else:
        return []
    if not np.all(np.isfinite(tau)):
        return []
    dt = np.dtype(dtype)
    fam = class_family(f["class"])
    out = []

    def make(axis, index, unit, value0, grid):
        def inputs(values):
            t = np.repeat(tau[None, :], len(values), axis=0)
            t[:, index] = np.asarray(values)[:, None] * unit[None, :]
            if element:
                ref = evaluate(group, "exp", [t], convention, dtype=dtype)
                return [np.asarray(ref.rounded, dt)]
            return [t.astype(dt)]

        g = np.unique(np.concatenate([grid, [value0]]))
        return Direction(group, op, dtype, value0, inputs, float(g[-1]), fam, axis, g)

    if group == "Sim3":
        lam = float(tau[6])
        sign = -1.0 if lam < 0 else 1.0
        lo = 1e-300
        grid = np.geomspace(lo, LAMBDA_MAX, AXIS_POINTS)
        if 0 < abs(lam) <= LAMBDA_MAX:
            out.append(make("|λ|", [6], np.array([sign]), abs(lam), grid))
    trans = _translation_index(group, convention)
    if op not in ("V", "V_inv") and trans:
        rho = tau[trans]
        norm = _norm(rho)
        if norm > 0 and math.isfinite(norm):
            grid = norm * np.geomspace(1 / SCALE_SPAN, SCALE_SPAN, AXIS_POINTS)
            grid = grid[np.isfinite(grid) & (grid > 0) & (grid < 1e300)]
            out.append(make("‖ρ‖", trans, rho / norm, norm, grid))
    return out


# --- measuring along the direction -------------------------------------------------------------

@dataclass
class Measure:
    """Excess error (eps) at each θ, NaN where the output was not finite or the call failed."""

    theta: np.ndarray
    error: np.ndarray
    excess: np.ndarray
    bad: np.ndarray
    kappa: np.ndarray | None = None


FAMILY_MASKS = {"wrong answer": ("wrong answer",), "non-finite": ("NaN", "inf"),
                "non-principal": ("non-principal",)}
"""The point classes (``verify.verdict.defect.point_masks``) that make a point bad for a defect
of each class family."""


KAPPA_SAMPLE = 4
KAPPA_MARGIN = 16.0
"""During bisection κ is computed only where the error could be within this factor of the
bound times the largest κ seen along the direction; past that the point is wrong whatever κ
is (κ varies smoothly along the direction and the grid samples it up to the poles)."""


def measure_along(client, d: Direction, thetas: np.ndarray, convention,
                  kappa_seen: float | None = None, kappa_known: float | None = None
                  ) -> Measure:
    """Call the target (``client``: a worker) at ``thetas`` along ``d`` and measure each
    output against the reference, κ where the error passes the bound (within
    ``KAPPA_MARGIN`` of it times ``kappa_seen`` when that is given); a point is bad by the
    findings' definition (``verify.verdict.defect.point_masks``). ``kappa_known``: κ at
    every point (a bracket too narrow for κ to change), none computed."""
    from reference.precise import Status, condition_numbers, evaluate
    from verify import metrics

    thetas = np.asarray(thetas, np.float64)
    inputs = d.inputs(thetas)
    wide = [np.asarray(a, np.float64) for a in inputs]
    n = len(thetas)
    ref = evaluate(d.group, d.op, wide, convention, dtype=d.dtype)
    res = client.call(d.group, d.op, inputs, d.dtype)
    if not res.ok:
        nan = np.full(n, np.nan)
        return Measure(thetas, nan, nan, np.ones(n, bool))
    got = np.asarray(res.output, np.float64).reshape(ref.hi.shape)
    certified = ref.status == Status.CERTIFIED
    is_a_log = _is_a_log(d, wide[0], convention) if d.op == "log" else None

    def errors(kappa):
        return metrics.measure(d.group, d.op, got, ref.hi, ref.lo, dtype=d.dtype,
                               convention=convention, branch_cut=ref.branch_cut,
                               certified=certified, condition=kappa, is_a_log=is_a_log)

    kappa = np.full(n, np.nan)
    e = errors(kappa)
    past = np.isfinite(e.normwise) & (e.normwise > BOUND)
    need = past.copy()
    if kappa_seen is not None:
        need &= e.normwise <= KAPPA_MARGIN * BOUND * max(kappa_seen, 1.0)
    def condition(mask):
        kappa[mask] = condition_numbers(d.group, d.op, [a[mask] for a in wide], convention)

    if past.any() and kappa_known is not None:
        kappa[:] = max(kappa_known, 1.0)
        e = errors(kappa)
    elif past.any():
        kappa[:] = 1.0
        if kappa_seen is None and past.sum() > KAPPA_SAMPLE:
            # κ first at every sixth point past the bound and at the largest errors
            idx = np.flatnonzero(past)
            sample = np.zeros(n, bool)
            sample[idx[::6]] = True
            sample[idx[np.argsort(e.normwise[idx])[-KAPPA_SAMPLE:]]] = True
            condition(sample)
            kappa_seen = float(np.nanmax(np.where(np.isfinite(kappa[sample]),
                                                  kappa[sample], 1.0)))
            need = past & ~sample & (e.normwise <= KAPPA_MARGIN * BOUND * max(kappa_seen, 1))
            kappa[past & ~sample] = max(kappa_seen, 1.0)
        elif kappa_seen is not None:
            kappa[past] = max(kappa_seen, 1.0)
        if need.any():
            condition(need)
        e = errors(kappa)
    masks = verdict_defect.point_masks(e)
    bad = np.zeros(n, bool)
    for cls in FAMILY_MASKS.get(d.family, ("wrong answer", "non-principal", "NaN", "inf")):
        bad |= masks[cls]
    return Measure(thetas, np.asarray(e.normwise, np.float64),
                   np.asarray(e.excess, np.float64), bad, kappa)


def _is_a_log(d: Direction, elements: np.ndarray, convention):
    """``metrics.IsALog`` for a batch: the reference Exp of the outputs on another branch."""
    from reference.precise import Status, evaluate
    from verify import metrics

    def check(idx, outputs):
        t = evaluate(d.group, "exp", [np.asarray(outputs, np.float64)], convention)
        return metrics.exp_reproduces(d.group, convention, elements[idx], t.hi, t.lo, d.dtype,
                                      t.status == Status.CERTIFIED)

    return check


def theta_grid(regimes: Sequence[str], max_theta: float, theta0: float) -> np.ndarray:
    """A geometric grid over the defect's regimes and their neighbours, denser near π and 2π
    where those are in range; always holds the reproducer's θ."""
    pos = [regime_position(r) for r in regimes if regime_position(r) is not None]
    if not pos:
        pos = [REGIME_ORDER.index("small")]
    lo_r = REGIME_ORDER[max(min(pos) - 1, 0)]
    hi_r = REGIME_ORDER[min(max(pos) + 1, len(REGIME_ORDER) - 1)]
    lo = max(REGIME_SPAN[lo_r][0], 1e-300)
    hi = min(REGIME_SPAN[hi_r][1], max_theta)
    lo = min(lo, theta0) if theta0 > 0 else lo
    hi = max(hi, theta0)
    hi = max(hi, lo * 2)
    decades = math.log10(hi / lo)
    grid = [np.geomspace(lo, hi, int(min(GRID_POINTS, 3 * decades + 10))), [theta0]]
    for pole in (math.pi, 2 * math.pi):
        if lo < pole - 1e-2 < hi or lo < pole < hi:
            d = np.geomspace(1e-15, 1e-2, POLE_POINTS) * pole
            grid += [pole - d, pole + d]
    g = np.unique(np.concatenate(grid))
    return g[(g >= lo) & (g <= min(hi, max_theta)) & (g > 0)]


NARROW = 1e-3
"""A bracket this narrow relative to θ's distance from 0, π and 2π (where κ varies) holds κ
constant to well within the bound's factor."""


def _scale(theta: float) -> float:
    return min(theta, abs(theta - math.pi), abs(theta - 2 * math.pi))


def _kappa_seen(seen: Sequence[Measure]) -> float:
    ks = [float(np.nanmax(m.kappa)) for m in seen
          if m.kappa is not None and np.isfinite(m.kappa).any()]
    return max(ks) if ks else 1.0


def _refine(client, d: Direction, convention, good: float, bad: float,
            seen: list[Measure]) -> tuple[float, float]:
    """Bisect (in batches) between a θ where the target is within the bound and one where it
    is not, to a few ulps of θ; returns the (good, bad) pair. Once the bracket is narrower
    than ``NARROW`` times θ's distance to 0, π or 2π, κ is taken as at its wrong end."""
    kappa_bad = None
    for _ in range(REFINE_ROUNDS):
        a, b = sorted((good, bad))
        if b - a <= 8 * np.spacing(b):
            break
        if b / a > 4:
            pts = np.geomspace(a, b, REFINE_POINTS + 2)[1:-1]
        else:
            pts = np.linspace(a, b, REFINE_POINTS + 2)[1:-1]
        pts = np.unique(pts)
        width = _scale(b) if d.axis == "θ" else b
        known = kappa_bad if (kappa_bad is not None and b - a < NARROW * width) else None
        m = measure_along(client, d, pts, convention, kappa_seen=_kappa_seen(seen),
                          kappa_known=known)
        seen.append(m)
        # walk from the good end towards the bad one: the first wrong point
        order = np.argsort(np.abs(pts - good))
        last_good = good
        for k in order:
            if m.bad[k]:
                bad = float(pts[k])
                if m.kappa is not None and math.isfinite(m.kappa[k]):
                    kappa_bad = float(m.kappa[k])
                break
            last_good = float(pts[k])
        good = last_good
    return good, bad


@dataclass
class Onset:
    theta: float | None
    side: str | None
    theta_high: float | None
    text: str
    axis: str = "θ"
    along: list = None  # Onsets along |λ| and ‖ρ‖ where the defect depends on them

    def to_dict(self) -> dict:
        out = {"theta": self.theta, "side": self.side, "theta_high": self.theta_high,
               "text": self.text}
        if self.along:
            out["along"] = [{"axis": o.axis, "low": o.theta, "side": o.side,
                             "high": o.theta_high, "text": o.text} for o in self.along]
        return out

    def with_along(self, along: Sequence[Onset]) -> Onset:
        """This θ onset with the other axes' where the defect starts or ends along them."""
        kept = [o for o in along if o.side is not None]
        if not kept:
            return self
        where = "at the worst input's θ, " + "; ".join(o.text for o in kept)
        text = f"{self.text}; {where}" if self.text else where
        return Onset(self.theta, self.side, self.theta_high, text, self.axis, kept)


def _fmt(theta: float) -> str:
    for pole, name in ((math.pi, "π"), (2 * math.pi, "2π")):
        off = theta - pole
        if abs(off) < 0.1 and off != 0:
            return f"{name} {'−' if off < 0 else '+'} {abs(off):.1e}"
    return f"{theta:.2g}" if theta >= 0.1 else f"{theta:.1e}"


def onset_text(side: str | None, theta: float | None, theta_high: float | None,
               axis: str = "θ") -> str:
    fmt = _fmt if axis == "θ" else (lambda v: f"{v:.2g}")
    if side == "below":
        return f"wrong below {axis} ≈ {fmt(theta)}"
    if side == "above":
        return f"wrong above {axis} ≈ {fmt(theta)}"
    if side == "between":
        return f"wrong between {axis} ≈ {fmt(theta)} and {fmt(theta_high)}"
    return ""


def bad_run(bad: np.ndarray, at: int) -> tuple[int, int]:
    """First and last index of the run of bad grid points holding ``at`` (the reproducer's
    θ), or of the longest run when ``at`` is not bad."""
    runs, start = [], None
    for i, b in enumerate(list(bad) + [False]):
        if b and start is None:
            start = i
        elif not b and start is not None:
            runs.append((start, i - 1))
            start = None
    for r in runs:
        if r[0] <= at <= r[1]:
            return r
    return max(runs, key=lambda r: r[1] - r[0])


def measure_onset(client, d: Direction, regimes: Sequence[str], convention
                  ) -> tuple[Onset, list[Measure]]:
    """The θ range where the target is wrong along ``d`` (or the range of ``d.axis``),
    bisected to a few ulps."""
    grid = theta_grid(regimes, d.max_theta, d.theta0) if d.grid is None else d.grid
    m = measure_along(client, d, grid, convention)
    seen = [m]
    bad = np.flatnonzero(m.bad)
    ax, fmt = d.axis, (_fmt if d.axis == "θ" else (lambda v: f"{v:.2g}"))
    if bad.size == 0:
        return Onset(None, None, None, "within the bound everywhere along the reproducer's "
                     f"direction ({ax} from {fmt(grid[0])} to {fmt(grid[-1])})", ax), seen
    first, last = bad_run(m.bad, int(np.argmin(np.abs(grid - d.theta0))))
    low = high = None
    if first > 0:
        _, low = _refine(client, d, convention, float(grid[first - 1]), float(grid[first]),
                         seen)
    if last < grid.size - 1:
        _, high = _refine(client, d, convention, float(grid[last + 1]), float(grid[last]),
                          seen)
    if low is None and high is None:
        return Onset(None, None, None, f"wrong over the whole range measured ({ax} from "
                     f"{fmt(grid[0])} to {fmt(grid[-1])})", ax), seen
    if low is None:
        side, theta, theta_high = "below", high, None
    elif high is None:
        side, theta, theta_high = "above", low, None
    else:
        side, theta, theta_high = "between", low, high
    return Onset(theta, side, theta_high, onset_text(side, theta, theta_high, ax), ax), seen


def measure_along_axes(client, f: dict, convention, log=None
                       ) -> list[tuple[Onset, list[Measure], float]]:
    """The onsets along |λ| and ‖ρ‖ at the worst input's φ (``secondary_directions``), each
    bisected as θ's, with its measures and the worst input's value on the axis; an axis the
    defect does not depend on over the range measured (wrong, or right, everywhere along it)
    gives an Onset without a side."""
    out = []
    for d in secondary_directions(f, convention):
        try:
            onset, seen = measure_onset(client, d, (), convention)
            out.append((onset, seen, d.theta0))
        except Exception as exc:  # the θ onset stands without it
            if log:
                log(f"defects: {f['target']} {d.group}.{d.op} along {d.axis}: {exc}")
    return out


def regime_onset(regimes: Sequence[str]) -> Onset:
    """The onset a record alone gives: the span of the regimes where the findings are."""
    pos = sorted(p for p in (regime_position(r) for r in regimes) if p is not None)
    euler = [r for r in EULER_SPANS if r in regimes]
    if not pos and euler:
        return Onset(None, None, None, "in the sampled regimes " + "; ".join(
            f"{r} ({EULER_SPANS[r]})" for r in euler) + "; not measured")
    if not pos:
        return Onset(None, None, None, "the case failed as a whole")
    lo = REGIME_SPAN[REGIME_ORDER[pos[0]]][0]
    hi = REGIME_SPAN[REGIME_ORDER[pos[-1]]][1]
    names = ", ".join(REGIME_ORDER[p] for p in pos)
    if hi == 0:
        return Onset(None, None, None, "at θ = 0 exactly (regime zero); not measured")
    return Onset(None, None, None, f"in the sampled regimes {names} (θ from {_fmt(lo)} to "
                                   f"{_fmt(hi)}); not measured")


# --- scaling and diagnosis ---------------------------------------------------------------------

@dataclass
class Scaling:
    kind: str
    slope: float | None

    def to_dict(self) -> dict:
        return {"kind": self.kind, "slope": self.slope}


def _in_onset(theta: np.ndarray, onset: Onset | None) -> np.ndarray:
    keep = np.ones(theta.shape, bool)
    if onset is None or onset.side is None:
        return keep
    if onset.side == "below":
        return theta <= onset.theta
    keep &= theta >= onset.theta
    if onset.side == "between":
        keep &= theta <= onset.theta_high
    return keep


def _peak_side(theta: np.ndarray, err: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """Where the error peaks inside the range (a switch between a series that grows with θ
    and a closed form that cancels as θ shrinks), the side of the peak spanning more decades
    of θ: one mechanism, one slope."""
    if keep.sum() < 5:
        return np.ones(theta.shape, bool)
    k = np.flatnonzero(keep)
    peak = theta[k[int(np.argmax(np.where(np.isfinite(err[k]), err[k], -np.inf)))]]
    lo, hi = theta[k].min(), theta[k].max()
    if peak <= lo or peak >= hi:
        return np.ones(theta.shape, bool)
    below = math.log(peak / lo) >= math.log(hi / peak)
    return theta <= peak if below else theta >= peak


def fit_scaling(measures: Sequence[Measure], cls: str, onset: Onset | None = None,
                axis: str = "θ") -> Scaling:
    """Slope of log error against log θ (or log of ``axis``) over the wrong points measured
    inside the onset's range."""
    if class_family(cls) == "non-principal":
        return Scaling("non-principal", None)
    if class_family(cls) == "failure":
        return Scaling("crash", None)
    th = np.concatenate([m.theta for m in measures]) if measures else np.array([])
    err = np.concatenate([m.excess for m in measures]) if measures else np.array([])
    bad = np.concatenate([m.bad for m in measures]) if measures else np.array([], bool)
    if class_family(cls) == "non-finite" or (bad.any() and not np.isfinite(err[bad]).any()):
        return Scaling("non-finite", None)
    keep = bad & np.isfinite(err) & (err > 0) & (th > 0) & _in_onset(th, onset)
    keep &= _peak_side(th, err, keep)
    # points where every digit is gone (a returned 0, a saturated error) are flat by force
    unsaturated = keep & (err < SATURATED)
    if unsaturated.sum() >= 3:
        keep = unsaturated
    elif keep.sum() >= 3:
        return Scaling("saturated", 0.0)
    if keep.sum() < 3:
        return Scaling("not measured", None)
    x, y = np.log(th[keep]), np.log(err[keep])
    # near a pole, the distance to it is the variable that matters
    pole = next((p for p in (math.pi, 2 * math.pi)
                 if axis == "θ" and np.all(np.abs(th[keep] - p) < 0.5)), None)
    if pole is not None:
        x = np.log(np.abs(th[keep] - pole) + 1e-300)
    if np.ptp(x) < 1e-9:
        return Scaling("flat", 0.0)
    slope = float(np.polyfit(x, y, 1)[0])
    if abs(slope) < 0.3:
        kind = "flat"
    elif slope < 0:
        kind = f"grows as {'the distance to the pole' if pole else axis} shrinks"
    else:
        kind = f"grows with {'the distance to the pole' if pole else axis}"
    return Scaling(kind, round(slope, 2))


def angle_share(f: dict, convention) -> float | None:
    """For a Log: how much of the error is in the angle ‖φ‖ rather than the axis,
    |‖φ_got‖ − ‖φ‖| / ‖φ_got − φ‖ (≈ 1 when the angle is wrong, as from acos; ≈ 0 when only
    the axis is, as from dividing by sin θ)."""
    from verify import metrics

    r = f.get("reproducer") or {}
    if f["op"] != "log" or not r.get("got") or not r.get("expected_hi"):
        return None
    rot = metrics.tangent_rotation_slice(f["group"], convention)
    got = _hexes(r["got"])[rot]
    want = (_hexes(r["expected_hi"]) + _hexes(r.get("expected_lo")
                                               or ["0"] * len(r["expected_hi"])))[rot]
    diff = float(np.linalg.norm(got - want))
    if not (np.all(np.isfinite(got)) and diff > 0):
        return None
    return abs(float(np.linalg.norm(got)) - float(np.linalg.norm(want))) / diff


def _euler_diagnosis(regimes: Sequence[str], failure: str) -> str:
    from verify.verdict.defect import WRONG_FAILURES

    if failure in WRONG_FAILURES:
        return "Euler ranges or lock choice"
    if set(regimes) <= set(EULER_LOCK_REGIMES) or set(regimes) <= {*EULER_LOCK_REGIMES,
                                                                     "near_identity"}:
        return "gimbal lock unhandled"
    return "wrong Euler decomposition"


def diagnose(cls: str, op: str, regimes: Sequence[str], onset: Onset, scaling: Scaling,
             theta: float | None = None, angle: float | None = None,
             lead: tuple[Onset, Scaling, float] | None = None,
             failure: str = "") -> tuple[str, str]:
    """A class of ``DIAGNOSES`` and the evidence for it: ``theta`` the worst input's θ,
    ``angle`` its ``angle_share`` (Log). ``lead``: where θ does not bound the defect but
    another axis does (|λ|: a λ coefficient's own switch), that axis's onset, scaling and the
    worst input's value on it, which the diagnosis is then read from."""
    fam = class_family(cls)
    regs = [r for r in REGIME_ORDER if r in regimes]
    evidence = [f"class {cls}", f"regimes {', '.join(regs) if regs else 'the whole case'}"]
    if theta is not None:
        evidence.append(f"worst at θ = {_fmt(theta)}")
    if lead is not None:
        onset, scaling, theta = lead
        evidence.append(f"θ does not bound it ({onset.axis} does); worst at {onset.axis} = "
                        f"{theta:.2g}")
        regs = [r for r in regs if regime_position(r) is not None
                and regime_position(r) < REGIME_ORDER.index("near_pi")] or ["small"]
    var = onset.axis
    if scaling.slope is not None:
        evidence.append(f"slope {scaling.slope:+.2f} of log error vs log "
                        f"{var if 'pole' not in scaling.kind else 'distance to the pole'}")
    if onset.text and onset.side:
        evidence.append(onset.text)
    if angle is not None:
        evidence.append(f"{angle:.0%} of the error in the angle")

    def done(name):
        return name, "; ".join(evidence)

    def near_pole():
        if op != "log":
            return "division by sin θ near π"
        # acos of the cos part keeps the angle to ε/δ (δ = π − θ) but leaves the axis to
        # sin θ·u, all rounding; dividing (R − Rᵀ) by sin θ scales the vector by the rounding
        # of its own length: the error is then in the angle
        return ("division by sin θ near π" if angle is not None and angle >= 0.5
                else "acos/asin near ±1")

    if fam == "failure":
        return done("crash")
    if fam == "non-principal":
        return done("non-principal branch")
    if op.startswith(("to_euler_", "from_euler_")):
        return done(_euler_diagnosis(regimes, failure))
    everywhere = onset.side is None and "whole range" in (onset.text or "") or (
        onset.side == "above" and (onset.theta or 1.0) < 1e-12)
    if op in OFFSET_OPS and fam == "wrong answer" and everywhere:
        # wrong at every distance between the two elements, from 1e-12 apart (or less) on:
        # not a θ-dependent formula of X⁻¹Y but a difference of the two elements' own logs
        return done("not through X⁻¹Y")
    pos = [regime_position(r) for r in regs]
    if theta is None and pos:
        theta = REGIME_SPAN[REGIME_ORDER[max(pos)]][0]
    past_pi = onset.side is None or (onset.theta or 0) > math.pi - 1e-2
    if lead is not None:
        pass  # a λ series' switch: read from the slope below
    elif theta is not None and theta >= SMALL_SIDE and past_pi:
        if math.pi + 1e-2 < theta < 2 * math.pi - 1e-2 and op != "log":
            return done("missing branch past π")
        return done(near_pole())
    elif theta is not None and theta >= SMALL_SIDE and (onset.theta or 0) < SMALL_SIDE:
        # the worst point lies near π but the target is wrong from small θ on: one fault
        # over the whole range, read from the slope below
        pass
    elif theta is not None and theta >= SMALL_SIDE:
        return done(near_pole())
    if fam == "non-finite":
        # 0/0 at or near θ = 0: the closed form is kept down to where it divides by zero
        return done("switch too late")
    if regs and set(regs) <= {"zero", "subnormal"}:
        return done("flush-to-zero")
    slope = scaling.slope
    if scaling.kind == "saturated":
        # every digit lost: a returned 0 where θ² underflows, or a dropped term
        tiny_onset = onset.side == "below" and (onset.theta or 1.0) < UNDERFLOW_THETA
        return done("flush-to-zero" if tiny_onset or set(regs) <= {"zero", "subnormal", "tiny"}
                    else "truncated series")
    if slope is None:
        return done("catastrophic cancellation")
    if slope <= -0.3:
        if op == "log" and slope <= -1.5 and (angle is None or angle >= 0.5):
            return done("acos/asin near ±1")
        return done("switch too late" if onset.side == "between" else
                    "catastrophic cancellation")
    if slope >= EARLY_SLOPE and onset.side == "between":
        return done("switch too early")
    if slope >= 0.3:
        # an error of first order in θ from the smallest θ on: not a series truncated at
        # θ^2k too early but one whose leading term is wrong or missing
        evidence.append(f"the error is of first order in {var}: a term of the series is "
                        "missing or wrong, not truncated late")
    return done("truncated series")


# --- the fix -----------------------------------------------------------------------------------

COEFFICIENTS = {
    ("SO3", "exp"): ("A", "B"), ("SO3", "jl"): ("B", "C"), ("SO3", "jr"): ("B", "C"),
    ("SO3", "jl_inv"): ("D",), ("SO3", "jr_inv"): ("D",), ("SO3", "log"): ("A", "E"),
    ("SE3", "exp"): ("A", "B", "C"), ("SE3", "V"): ("B", "C"), ("SE3", "V_inv"): ("D",),
    ("SE3", "log"): ("A", "E", "D"), ("SE3", "jl"): ("Q00", "Q11", "Q21"),
    ("SE3", "jr"): ("Q00", "Q11", "Q21"), ("SE3", "jl_inv"): ("D", "Q00", "Q11", "Q21"),
    ("SE3", "jr_inv"): ("D", "Q00", "Q11", "Q21"), ("SO2", "exp"): ("A", "B"),
    ("SE2", "exp"): ("A", "B"), ("SE2", "log"): ("E",), ("SE2", "jl"): ("A", "B"),
    ("SE2", "jr"): ("A", "B"), ("SE2", "jl_inv"): ("E",), ("SE2", "jr_inv"): ("E",),
    ("S3", "exp"): ("A",), ("S3", "log"): ("A",),
    # J⁻¹(Log X): the Log's coefficients, then the Jacobian inverse's
    ("SO3", "jl_inv_log"): ("A", "E", "D"), ("SO3", "jr_inv_log"): ("A", "E", "D"),
    ("SE3", "jl_inv_log"): ("A", "E", "D", "Q00", "Q11", "Q21"),
    ("SE3", "jr_inv_log"): ("A", "E", "D", "Q00", "Q11", "Q21"),
    ("SE2", "jl_inv_log"): ("E",), ("SE2", "jr_inv_log"): ("E",),
    ("S3", "jl_inv_log"): ("A", "D"), ("S3", "jr_inv_log"): ("A", "D"),
}
"""The coefficient functions (``verify.exemplary.coefficients``) an op's closed form uses."""

FORMULAS = {
    "acos/asin near ±1":
        "recover the angle as θ = atan2(‖axis part‖, cos part) (atan2(|v|, w) for a quaternion), "
        "never acos/asin of a value near ±1",
    "division by sin θ near π":
        "near π take the axis from the symmetric part of R (R + Rᵀ)/2 − cos θ·I, and write the "
        "coefficients with E = (θ/2)·cot(θ/2) rather than dividing by sin θ",
    "missing branch past π":
        "reduce θ into [0, π] (θ ↦ 2π − θ about −u) before the closed form",
    "flush-to-zero":
        "keep subnormal θ on the series path (θ < switch), so no θ² underflows into a 0/0",
    "non-principal branch":
        "return the principal logarithm: θ ∈ [0, π], the quaternion taken with w ≥ 0",
    "crash":
        "validate the input and evaluate by the same formulas for every θ, without raising",
    "not through X⁻¹Y":
        "compute Y ⊖ X as Log(X⁻¹·Y) (interpolate as X·Exp(t·Log(X⁻¹·Y))), never from Log(X) "
        "and Log(Y) apart",
    "gimbal lock unhandled":
        "β = atan2(sin part, hypot of the two cos parts), α from the entries that vanish at the "
        "lock, γ from the 2×2 block left after undoing α; exactly at the lock γ = 0 "
        "(verify/exemplary/euler.py)",
    "Euler ranges or lock choice":
        "declare the ranges (euler_range) and the lock choice (euler_lock) the library "
        "documents, or return the canonical ones",
    "wrong Euler decomposition":
        "check the sequence's axis order and signs against R = R_i(α) R_j(β) R_k(γ) "
        "(reference/euler.py) with the conformance check",
}


def _series_text(names: Sequence[str], dtype: str) -> str:
    from verify.exemplary import coefficients

    try:
        rules = coefficients.rules()
    except (OSError, ValueError, KeyError):
        return ""
    parts = []
    for name in names:
        rule = rules.get((name, dtype))
        if rule is not None:
            parts.append(f"{name}: {rule.order}-term series in θ² below θ = {rule.switch:.2g}, "
                         f"closed form '{rule.form}' above")
    return "; ".join(parts)


def fix_text(diagnosis: str, group: str, ops: Sequence[str], dtype: str) -> str:
    if diagnosis in FORMULAS:
        return f"the exemplary implementation: {FORMULAS[diagnosis]}"
    names = list(dict.fromkeys(n for op in ops for n in COEFFICIENTS.get((group, op), ())))
    series = _series_text(names, dtype)
    how = {"catastrophic cancellation": "switch to the Taylor series below the point where "
                                        "the closed form cancels",
           "switch too late": "switch to the Taylor series at a larger θ",
           "switch too early": "switch to the closed form at a smaller θ, or keep more terms",
           "truncated series": "keep enough terms of the series for the θ it is used at"}
    head = how.get(diagnosis, "evaluate by the exemplary implementation's coefficients")
    if group == "Sim3":
        return (f"the exemplary implementation: {head}; for Sim(3) the λ coefficients "
                f"(sim3_phi1..3) switch on |λ| as well (lieverify advise)")
    return f"the exemplary implementation: {head}" + (f" ({series})" if series else "")


# --- conventions: the exemplary implementation works in the note's ---------------------------

def _to_note_tangent(group: str, tau: np.ndarray, convention) -> np.ndarray:
    """A tangent vector of ``convention`` in the note's order (φ first)."""
    from reference.conventions import NOTE
    from verify import metrics

    src = metrics.tangent_rotation_slice(group, convention)
    dst = metrics.tangent_rotation_slice(group, NOTE)
    if src == dst:
        return tau
    n = tau.shape[-1]
    rot = list(range(n))[src]
    rest = [i for i in range(n) if i not in rot]
    order = [None] * n
    dst_rot = list(range(n))[dst]
    dst_rest = [i for i in range(n) if i not in dst_rot]
    for a, b in zip(rot, dst_rot):
        order[b] = a
    for a, b in zip(rest, dst_rest):
        order[b] = a
    return tau[..., order]


def exemplary_error(f: dict, client, convention) -> float | None:
    """The exemplary target's normwise error (eps) at the finding's point, against the
    reference: the same tangent (in the note's order), or for Log the element the reference
    Exp gives for the reference Log of the input. None where the op takes other inputs."""
    from reference import ops as catalogue
    from reference.conventions import NOTE
    from reference.precise import evaluate
    from verify import metrics

    group, op, dtype = f["group"], f["op"], f["dtype"]
    r = f.get("reproducer") or {}
    if not r.get("input"):
        return None
    kinds = catalogue.op(group, op).inputs
    dt = np.dtype(dtype)
    if kinds == ("tangent",) or list(kinds) == ["tangent"]:
        tau = _to_note_tangent(group, _hexes(r["input"][0]), convention)
        x = tau[None, :].astype(dt)
    elif element_log(f, convention) is not None:
        tau = _to_note_tangent(group, element_log(f, convention), convention)
        x = np.asarray(evaluate(group, "exp", [tau[None, :]], NOTE, dtype=dtype).rounded, dt)
    else:
        return None
    ref = evaluate(group, op, [x.astype(np.float64)], NOTE, dtype=dtype)
    res = client.call(group, op, [x], dtype)
    if not res.ok:
        return None
    got = np.asarray(res.output, np.float64).reshape(ref.hi.shape)
    e = metrics.measure(group, op, got, ref.hi, ref.lo, dtype=dtype, convention=NOTE,
                        branch_cut=ref.branch_cut)
    v = float(e.normwise[0])
    return round(v, 3) if math.isfinite(v) else None


# --- the defects -------------------------------------------------------------------------------

NONFINITE_SCORE = 16.0
"""log₁₀ excess a non-finite or non-principal output, or a failure, counts as (beyond 1/eps of
float64)."""


def _cases_points(record: dict) -> dict[tuple[str, str], int]:
    return {(e["target"], e["case"]): e.get("count") or 0 for e in record.get("accuracy", [])}


def severity(record: dict, findings: Sequence[dict], members: Sequence[int]) -> dict:
    """Magnitude (the worst excess) and coverage (wrong points over the points sampled in the
    defect's cases)."""
    counts = _cases_points(record)
    fs = [findings[i] for i in members]
    ex = [f.get("excess_max") for f in fs if isinstance(f.get("excess_max"), (int, float))]
    ex += [f["reproducer"]["excess_eps"] for f in fs
           if isinstance((f.get("reproducer") or {}).get("excess_eps"), (int, float))]
    nonfinite = any(class_family(f["class"]) in ("non-finite", "failure", "non-principal")
                    for f in fs)
    excess_max = max(ex) if ex else None
    cases = {f["case"] for f in fs}
    total = sum(counts.get((fs[0]["target"], c), 0) for c in cases)
    points = sum(f.get("points") or 0 for f in fs)
    if total == 0:
        total = sum(f.get("of") or 0 for f in fs)
    coverage = min(points / total, 1.0) if total else 0.0
    mag = NONFINITE_SCORE if nonfinite else math.log10(max(excess_max or 1.0, 1.0))
    return {"rank": 0, "score": round(mag * (1 + coverage), 4), "excess_max": excess_max,
            "coverage": round(coverage, 4)}


def _ops_text(ops: Sequence[str]) -> str:
    from reference import ops as catalogue

    order = [op for g, op in catalogue.OPS]
    return ", ".join(sorted(set(ops), key=lambda o: order.index(o) if o in order else 99))


def _regimes(fs: Sequence[dict]) -> list[str]:
    regs = {f["regime"] for f in fs}
    return [r for r in REGIME_ORDER if r in regs] + sorted(regs - set(REGIME_ORDER))


def title(fs: Sequence[dict], diagnosis: str) -> str:
    group = "/".join(dict.fromkeys(f["group"] for f in fs))
    ops = _ops_text([f["op"] for f in fs])
    dtypes = "/".join(sorted({f["dtype"] for f in fs}, reverse=True))
    regs = [r for r in _regimes(fs) if r != "*"]
    where = (regs[0] if len(regs) == 1 else f"{regs[0]} to {regs[-1]}") if regs else \
        "every input"
    return f"{group} {ops} ({dtypes}), {where}: {diagnosis}"


def lead_axis(onset: Onset | None, along: Sequence[tuple[Onset, list[Measure], float]],
              cls: str) -> tuple[Onset, Scaling, float] | None:
    """Where θ does not bound the defect (wrong over the whole θ range measured) but |λ| does,
    |λ|'s onset, its scaling and the worst input's |λ|: the diagnosis is read from them."""
    if onset is None or onset.side is not None:
        return None
    for o, seen, value in along:
        if o.axis == "|λ|" and o.side is not None:
            return o, fit_scaling(seen, cls, o, axis=o.axis), value
    return None


def build_defect(record: dict, findings: Sequence[dict], members: Sequence[int], *,
                 onset: Onset | None = None, scaling: Scaling | None = None,
                 exemplary_eps: float | None = None,
                 lead: tuple[Onset, Scaling, float] | None = None) -> dict:
    fs = [findings[i] for i in members]
    worst = findings[worst_finding(findings, members)]
    regs = _regimes(fs)
    onset = onset or regime_onset(regs)
    scaling = scaling or fit_scaling([], worst["class"])
    conv = _convention(record, worst["target"])
    diagnosis, evidence = diagnose(worst["class"], worst["op"], regs, onset, scaling,
                                   reproducer_theta(worst), angle_share(worst, conv), lead,
                                   failure=(worst.get("reproducer") or {}).get("failure", ""))
    ops = [f["op"] for f in fs]
    fix = fix_text(diagnosis, worst["group"], ops, worst["dtype"])
    cases = list(dict.fromkeys(f["case"] for f in fs))
    snippet = (worst.get("snippet") or {}).get("source")
    return {"id": "", "target": worst["target"], "title": title(fs, diagnosis),
            "diagnosis": diagnosis, "evidence": evidence, "cases": cases, "regimes": regs,
            "findings": sorted(int(i) for i in members), "onset": onset.to_dict(),
            "scaling": scaling.to_dict(),
            "fix": {"text": fix, "exemplary_error_eps": exemplary_eps},
            "severity": severity(record, findings, members),
            "reproducer": worst.get("reproducer") or {}, "snippet": snippet,
            "issue_file": ""}


def file_name(defect_id: str) -> str:
    """A defect id as one file name: a target named by a path spec ("dir/file.py:obj") keeps
    its letters, digits, dots and dashes; anything else becomes "_"."""
    return re.sub(r"[^0-9A-Za-z.-]+", "_", defect_id).strip("._") or "defect"


def number_defects(record: dict, defects: list[dict]) -> list[dict]:
    """Rank within each target by score; ids ``<target>-<n>``; targets in record order; each
    finding of the record gains ``defect``."""
    order = [t["name"] for t in record.get("targets", [])]
    by: dict[str, list[dict]] = defaultdict(list)
    for d in defects:
        by[d["target"]].append(d)
    out = []
    for target in sorted(by, key=lambda t: (order.index(t) if t in order else len(order), t)):
        ranked = sorted(by[target], key=lambda d: (-d["severity"]["score"], d["findings"][0]))
        for n, d in enumerate(ranked, 1):
            d["id"] = f"{target}-{n}"
            d["severity"]["rank"] = n
            d["issue_file"] = f"issues/{file_name(d['id'])}.md"
            for i in d["findings"]:
                record["findings"][i]["defect"] = d["id"]
            out.append(d)
    return out


FINDING_KEYS = ("target", "case", "group", "op", "dtype", "regime", "class")


def check_record(record) -> list[dict]:
    """The record's findings, or ``UserError`` saying what is missing (before anything is
    computed or written)."""
    from verify.errors import UserError

    if not isinstance(record, dict) or not isinstance(record.get("findings"), list):
        raise UserError("defects: the record has no list of findings")
    for i, f in enumerate(record["findings"]):
        missing = [k for k in FINDING_KEYS if not isinstance(f, dict) or k not in f]
        if missing:
            raise UserError(f"defects: finding {i} lacks {', '.join(missing)}")
    return record["findings"]


def defects(record: dict) -> list[dict]:
    """The defects of a record from the record alone (no measurement); sets each finding's
    ``defect``."""
    found = check_record(record)
    groups = group_findings(found)
    return number_defects(record, [build_defect(record, found, g) for g in groups])


def _convention(record: dict, target: str):
    from reference.conventions import Convention

    for t in record.get("targets", []):
        if t["name"] == target and t.get("convention"):
            return Convention.from_dict(t["convention"])
    return Convention()


def measured_defects(record: dict, *, timeout: float = 30.0, log=None) -> list[dict]:
    """The defects of a record, measured: the onset along each group's worst input by its
    target's worker, groups of one code path merged where the onsets coincide, the scaling,
    and the exemplary error at the reproducer. A target whose worker will not start keeps the
    record-only fields."""
    from verify.worker.client import WorkerClient

    say = log or (lambda text: None)
    found = check_record(record)
    groups = group_findings(found)
    by_target: dict[str, list[int]] = defaultdict(list)
    for k, g in enumerate(groups):
        by_target[found[g[0]]["target"]].append(k)
    measured: dict[int, tuple[Onset, list[Measure]]] = {}
    for target, ks in by_target.items():
        conv = _convention(record, target)
        todo = []
        for k in ks:
            w = worst_finding(found, groups[k])
            try:
                d = direction(found[w], conv)
            except Exception as exc:  # a finding is not lost to its direction
                say(f"defects: {target} {found[w]['case']}: no direction ({exc})")
                d = None
            if d is not None and class_family(found[w]["class"]) != "failure":
                todo.append((k, d))
        if not todo:
            continue
        try:
            client = WorkerClient.for_target(target, timeout=timeout)
        except Exception as exc:
            say(f"defects: {target}: worker would not start ({exc}); onsets not measured")
            continue
        try:
            for k, d in todo:
                regs = _regimes([found[i] for i in groups[k]])
                try:
                    onset, seen = measure_onset(client, d, regs, conv)
                except Exception as exc:
                    say(f"defects: {target} {d.group}.{d.op}: onset not measured ({exc})")
                    continue
                w = worst_finding(found, groups[k])
                along = measure_along_axes(client, found[w], conv, say)
                measured[k] = (onset.with_along([a[0] for a in along]), seen, along)
        finally:
            client.close()
    onsets = [measured[k][0] if k in measured else None for k in range(len(groups))]
    merged = merge_by_onset(found, groups, onsets)
    # a merged group keeps the measurement of its worst member group
    of_group = {i: k for k, g in enumerate(groups) for i in g}
    try:
        exemplary = WorkerClient.for_target("exemplary", timeout=timeout)
    except Exception as exc:
        say(f"defects: exemplary worker would not start ({exc})")
        exemplary = None
    out = []
    try:
        for members in merged:
            w = worst_finding(found, members)
            m = measured.get(of_group[w])
            if m is None:
                ks = [of_group[i] for i in members if of_group[i] in measured]
                m = measured.get(ks[0]) if ks else None
            onset, seen, along = m if m is not None else (None, [], [])
            scaling = fit_scaling(seen, found[w]["class"], onset) if m is not None else None
            lead = lead_axis(onset, along, found[w]["class"])
            if lead is not None:
                scaling = lead[1]
            ex = None
            if exemplary is not None:
                try:
                    ex = exemplary_error(found[w], exemplary, _convention(record,
                                                                          found[w]["target"]))
                except Exception as exc:
                    say(f"defects: exemplary at {found[w]['case']}: {exc}")
            out.append(build_defect(record, found, members, onset=onset, scaling=scaling,
                                    exemplary_eps=ex, lead=lead))
    finally:
        if exemplary is not None:
            exemplary.close()
    return number_defects(record, out)
