"""κ from the derivative (``reference.precise.condition_numbers``) and its cached, parallel
harness path (``verify.truth.condition_numbers``, used by ``verify.runner.condition``).

The near-2π cases check κ against an independent derivative computed here with mpmath alone
(nothing from ``reference``): SE(3) J_l⁻¹ and J_r⁻¹ as the inverse of the defining series
Σ (±ad ξ)ⁿ/(n+1)! at 150 digits, V⁻¹ from its closed form, differentiated by a central
difference of relative step 1e-40 — with the same κ definition, the worst first-order change
max over signs s of ‖Σ_j s_j x_j ∂y/∂x_j‖ / ‖y‖, searched here by ``itertools.product``.
"""

import itertools
import json
from pathlib import Path

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.conventions import NOTE, Convention
from reference.precise import condition_numbers, evaluate
from reference.precise.condition import EXACT_SIGNS, STEP_BITS, worst_signed_norm
from verify import truth as tr
from verify.sampling import Case, sample
from verify.sampling.inputs import from_inputs

REPORT = Path(__file__).resolve().parents[2] / "reports" / "report.json"

# --- an independent derivative, mpmath only -------------------------------------------------

DPS = 150


def _skew(v):
    return mpmath.matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _ad(tau):
    """ad(ξ) in the note's [φ, ρ] order: [[Φ, 0], [P, Φ]] (Φ = φ^, P = ρ^)."""
    phi, rho = _skew(tau[:3]), _skew(tau[3:])
    a = mpmath.zeros(6, 6)
    for i in range(3):
        for j in range(3):
            a[i, j] = a[i + 3, j + 3] = phi[i, j]
            a[i + 3, j] = rho[i, j]
    return a


def _series(a, terms=230):
    """Σ aⁿ/(n+1)!; ‖ad‖ ≈ 2π here, so 230 terms leave < 10⁻²⁰⁰."""
    s = mpmath.eye(a.rows)
    t = mpmath.eye(a.rows)
    for k in range(1, terms):
        t = t * a / (k + 1)
        s += t
    return s


def _jl_inv(tau):
    return mpmath.inverse(_series(_ad(tau)))


def _jr_inv(tau):
    return mpmath.inverse(_series(-_ad(tau)))


def _v_inv(tau):
    """V⁻¹ = I − ½Φ + (1/θ²)(1 − θ sin θ / (2(1 − cos θ))) Φ²."""
    phi = _skew(tau[:3])
    th = mpmath.sqrt(sum(c * c for c in tau[:3]))
    c = (1 - th * mpmath.sin(th) / (2 * (1 - mpmath.cos(th)))) / th**2
    return mpmath.eye(3) - phi / 2 + c * phi * phi


MP_OPS = {"jl_inv": _jl_inv, "jr_inv": _jr_inv, "V_inv": _v_inv}


def _flat(m):
    return [m[i, j] for i in range(m.rows) for j in range(m.cols)]


def _worst_over_signs(columns, norm):
    """max over every sign vector s (itertools, no symmetry used) of ‖Σ s_j c_j‖ / norm."""
    best = mpmath.mpf(0)
    for signs in itertools.product((1, -1), repeat=len(columns)):
        total = [sum(s * c[i] for s, c in zip(signs, columns)) for i in range(len(columns[0]))]
        best = max(best, mpmath.sqrt(sum(v * v for v in total)))
    return best / (norm if norm != 0 else 1)


def _mp_columns(f, xs, rel):
    """x_j ∂f/∂x_j for each nonzero x_j, central differences of relative step ``rel``."""
    columns = []
    for j, xj in enumerate(xs):
        if xj == 0:
            continue
        h = abs(xj) * rel
        up, down = list(xs), list(xs)
        up[j], down[j] = xj + h, xj - h
        columns.append([xj * (a - b) / (2 * h) for a, b in zip(f(up), f(down))])
    return columns


def mp_kappa(op: str, x: list[float]) -> float:
    f = MP_OPS[op]
    with mpmath.workdps(DPS):
        xs = [mpmath.mpf(v) for v in x]
        y = _flat(f(xs))
        ny = mpmath.sqrt(sum(v * v for v in y))
        columns = _mp_columns(lambda v: _flat(f(v)), xs, mpmath.mpf(10) ** -40)
        return float(_worst_over_signs(columns, ny))


def test_the_independent_closed_form_and_series_agree():
    """V⁻¹ closed form = the inverse of Σ Φⁿ/(n+1)! (SO(3)'s J_l), and J_l⁻¹'s diagonal blocks
    are V⁻¹: the mpmath side is consistent with itself."""
    tau = [0.3, -1.2, 2.0, 0.5, 0.25, -4.0]
    with mpmath.workdps(60):
        xs = [mpmath.mpf(v) for v in tau]
        v_inv = _v_inv(xs)
        series = mpmath.inverse(_series(_skew(xs[:3]), terms=120))
        jl = _jl_inv(xs)
        for i in range(3):
            for j in range(3):
                assert abs(v_inv[i, j] - series[i, j]) < mpmath.mpf(10) ** -50
                assert abs(jl[i, j] - v_inv[i, j]) < mpmath.mpf(10) ** -50
                assert abs(jl[i + 3, j + 3] - v_inv[i, j]) < mpmath.mpf(10) ** -50


# --- the near-2π reproducers of the report ----------------------------------------------------

NEAR_2PI = [("pytransform3d", "jr_inv"), ("pytransform3d", "V_inv"),
            ("sophus-rs", "jl_inv"), ("sophus-rs", "V_inv")]


def _reproducer(target: str, op: str):
    if not REPORT.exists():
        pytest.skip(f"{REPORT} is not there")
    report = json.loads(REPORT.read_text())
    conv = next(Convention.from_dict(t["convention"]) for t in report["targets"]
                if t["name"] == target)
    for entry in report["accuracy"]:
        if (entry["target"], entry["case"]) == (target, f"SE3.{op}.float64"):
            for reg in entry.get("regimes", []):
                if reg["regime"] == "near_2pi" and reg.get("worst"):
                    return reg["worst"], conv
    pytest.skip(f"the report has no near_2pi reproducer of {target} SE3.{op}")


@pytest.mark.parametrize("target, op", NEAR_2PI)
def test_kappa_at_the_near_2pi_reproducers_is_the_derivative(target, op):
    """J⁻¹ and V⁻¹ of SE(3) have a pole at θ = 2π, an ulp or so from these inputs: κ from the
    derivative matches the independent one within 10 %, and so does the report's record. (A
    two-ulp central difference was off by a factor of 3 to 70 here, and the max over single
    components by up to 3: the pole is approached along φ, a move its components share.)"""
    worst, conv = _reproducer(target, op)
    x = [[float.fromhex(h) for h in row] for row in worst["input"]]
    kappa = float(condition_numbers("SE3", op, [np.array(r)[None, :] for r in x], conv)[0])
    truth = mp_kappa(op, x[0])
    assert truth > 1e15
    assert kappa == pytest.approx(truth, rel=0.1)
    recorded = worst.get("condition")
    if recorded is not None:  # the report's κ is this one
        assert recorded == pytest.approx(truth, rel=0.1)


# --- closed forms, zero components, the branch cut, failures ----------------------------------

def test_so2_exp_kappa_is_the_angle():
    """R(θ) has ‖R‖ = ‖dR/dθ‖ = √2, so κ = |θ| exactly."""
    theta = np.array([[0.7], [-3.0], [1e5], [2.0**-1000]])
    kappa = condition_numbers("SO2", "exp", [theta])
    np.testing.assert_allclose(kappa, np.abs(theta[:, 0]), rtol=1e-12)


def _so3_jl(phi):
    th = np.linalg.norm(phi)
    p = np.array([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
    return np.eye(3) + (1 - np.cos(th)) / th**2 * p + (th - np.sin(th)) / th**3 * p @ p


def test_so3_exp_kappa_matches_its_closed_form():
    """∂R/∂φ_j = (J_l e_j)^ R, so κ = max over signs of ‖Σ_j s_j φ_j (J_l e_j)^ R‖ / √3."""
    phis = np.array([[0.3, -1.1, 0.7], [2.5, 1.0, -0.4], [1e-3, 2e-3, -5e-4]])
    kappa = condition_numbers("SO3", "exp", [phis])
    for phi, k in zip(phis, kappa):
        jl = _so3_jl(phi)
        th = np.linalg.norm(phi)
        p = np.array([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
        r = np.eye(3) + np.sin(th) / th * p + (1 - np.cos(th)) / th**2 * p @ p
        cols = [phi[j] * (_hat(jl[:, j]) @ r).ravel() for j in range(3)]
        want = max(np.linalg.norm(sum(s * c for s, c in zip(signs, cols)))
                   for signs in itertools.product((1, -1), repeat=3)) / np.sqrt(3)
        assert k == pytest.approx(want, rel=1e-9)
        assert k > max(np.linalg.norm(c) for c in cols) / np.sqrt(3)  # more than one at a time


def _hat(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def test_a_pole_along_a_shared_direction_counts_every_component():
    """J_l⁻¹ of SO(3) near θ = 2π about (1, 1, 1)/√3: the pole is approached radially, a move
    all three components share, so their effects add: κ is about three times what one
    component alone forces (the max over j that the old κ took, which failed correct code
    near 2π), and matches the independent derivative."""
    u = np.ones(3) / np.sqrt(3.0)
    phi = (2 * np.pi - 1e-9) * u
    tau = np.concatenate([phi, [0.5, -0.25, 1.0]])[None, :]
    kappa = float(condition_numbers("SE3", "jl_inv", [tau])[0])
    assert kappa == pytest.approx(mp_kappa("jl_inv", tau[0].tolist()), rel=0.01)
    with mpmath.workdps(DPS):
        xs = [mpmath.mpf(v) for v in tau[0]]
        y = _flat(_jl_inv(xs))
        ny = mpmath.sqrt(sum(v * v for v in y))
        one_at_a_time = max(mpmath.sqrt(sum(v * v for v in c)) for c in
                            _mp_columns(lambda v: _flat(_jl_inv(v)), xs,
                                        mpmath.mpf(10) ** -40)) / ny
    assert 2.5 < kappa / float(one_at_a_time) < 3.01


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7).flatmap(lambda n: st.lists(
    st.lists(st.floats(-1e3, 1e3), min_size=4, max_size=4), min_size=n, max_size=n)))
def test_worst_signed_norm_is_the_worst_over_every_sign_vector(rows):
    c = np.array(rows)
    want = max(np.linalg.norm(np.array(signs) @ c)
               for signs in itertools.product((1.0, -1.0), repeat=len(rows)))
    assert worst_signed_norm(c) == pytest.approx(want, rel=1e-12, abs=1e-300)


def test_past_the_exhaustive_search_kappa_is_an_upper_bound():
    rng = np.random.default_rng(3)
    c = rng.normal(size=(EXACT_SIGNS + 1, 3))
    exact = max(np.linalg.norm(np.array(signs) @ c[:, :])
                for signs in itertools.product((1.0, -1.0), repeat=c.shape[0]))
    assert worst_signed_norm(c) >= exact * (1 - 1e-12)
    assert worst_signed_norm(c[:EXACT_SIGNS]) == pytest.approx(
        max(np.linalg.norm(np.array(signs) @ c[:EXACT_SIGNS])
            for signs in itertools.product((1.0, -1.0), repeat=EXACT_SIGNS)), rel=1e-12)


def test_exact_zero_components_are_skipped():
    """An exact zero is not rounded, so it forces nothing: about a coordinate axis only that
    component counts (J_l e_0 = e_0), and at φ = 0 κ is 0."""
    phis = np.array([[0.8, 0.0, 0.0], [0.0, 0.0, 0.0]])
    kappa = condition_numbers("SO3", "exp", [phis])
    assert kappa[0] == pytest.approx(0.8 * np.sqrt(2 / 3), rel=1e-12)
    assert kappa[1] == 0.0
    # V⁻¹ does not depend on ρ: at φ = 0 with ρ ≠ 0 nothing moves it
    tau = np.array([[0.0, 0.0, 0.0, 1.0, -2.0, 3.0]])
    assert condition_numbers("SE3", "V_inv", [tau])[0] < 1e-10


def test_at_the_branch_cut_kappa_is_one_sided():
    """R = 2uuᵀ − I (exactly symmetric: θ = π exactly, on the cut). Breaking the symmetry on
    one side keeps the principal axis, on the other flips it (a jump of 2πu: a quotient of
    ~2⁸⁰ ≈ 1e24); κ takes the side that is a derivative."""
    u = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    r = (2 * np.outer(u, u) - np.eye(3)).reshape(1, 9)
    assert evaluate("SO3", "log", [r]).branch_cut[0]
    kappa = condition_numbers("SO3", "log", [r])[0]
    assert np.isfinite(kappa) and kappa < 10


def _polar(m):
    """The orthogonal polar factor by Newton's iteration X ← (X + X⁻ᵀ)/2 (mpmath)."""
    x = m
    for _ in range(60):
        x = (x + mpmath.inverse(x).T) / 2
    return x


def _log_of_polar(entries):
    """φ = θ/(2 sin θ) (Q − Qᵀ)^∨ of the polar factor Q: accurate at 80 digits for θ < π − 1e-30."""
    q = _polar(mpmath.matrix([entries[0:3], entries[3:6], entries[6:9]]))
    d = [q[2, 1] - q[1, 2], q[0, 2] - q[2, 0], q[1, 0] - q[0, 1]]
    theta = mpmath.atan2(mpmath.sqrt(sum(v * v for v in d)) / 2,
                         (q[0, 0] + q[1, 1] + q[2, 2] - 1) / 2)
    return [theta / (2 * mpmath.sin(theta)) * v for v in d]


def _mp_log_kappa(row):
    with mpmath.workdps(80):
        xs = [mpmath.mpf(float(v)) for v in row]
        y = _log_of_polar(xs)
        ny = mpmath.sqrt(sum(v * v for v in y))
        return float(_worst_over_signs(_mp_columns(_log_of_polar, xs, mpmath.mpf(10) ** -25),
                                       ny))


def test_so3_log_kappa_near_pi_matches_an_independent_derivative():
    """(Replaces a metrics test that used ``mpmath.logm`` of the raw matrix.) The reference's
    Log is the Log of the polar factor, which drops the off-group part of a perturbation, and
    J_r⁻¹ stays bounded up to π: κ is O(1) near π about a generic axis, and about a coordinate
    axis (θ = atan2 of entries each known to its own relative precision) far below 1. Checked
    against mpmath (Newton's polar iteration, then θ/(2 sin θ)(Q − Qᵀ)^∨ at 80 digits)."""
    u = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    near = np.pi - 1e-6
    phis = np.array([[0.0, 0.0, 0.5], [0.0, 0.0, near], near * u, 2.0 * u])
    r = evaluate("SO3", "exp", [phis]).rounded
    kappa = condition_numbers("SO3", "log", [r])
    want = [_mp_log_kappa(row) for row in r]
    np.testing.assert_allclose(kappa, want, rtol=1e-6)
    assert kappa[1] < 1e-6 and 0.01 < kappa[2] < 10


def test_se3_exp_is_componentwise_in_the_input():
    """(Moved from the metrics tests.) SE(3) Exp with ‖ρ‖ ≫ ‖φ‖: the rotation block is still
    well conditioned, because each input component is rounded relative to itself (a normwise
    κ would be ~‖ρ‖/‖φ‖)."""
    tau = np.array([[1e-3, 2e-3, -1e-3, 1e4, -2e4, 3e4]])
    assert condition_numbers("SE3", "exp", [tau])[0] < 10


def test_a_point_the_reference_rejects_gets_nan():
    reflection = np.array([[1.0, 0, 0, 0, 1.0, 0, 0, 0, -1.0], np.eye(3).ravel()])
    kappa = condition_numbers("SO3", "log", [reflection])
    assert np.isnan(kappa[0]) and kappa[1] == 0.0


def test_inputs_are_validated():
    with pytest.raises(ValueError, match="expected"):
        condition_numbers("SO3", "exp", [np.zeros((2, 4))])
    with pytest.raises(ValueError, match="non-finite"):
        condition_numbers("SO3", "exp", [np.array([[np.nan, 0.0, 0.0]])])


def test_float32_inputs_are_taken_exactly():
    phis = np.array([[0.3, -1.1, 0.7]], dtype=np.float32)
    assert condition_numbers("SO3", "exp", [phis])[0] == pytest.approx(
        condition_numbers("SO3", "exp", [phis.astype(np.float64)])[0], rel=0)


# --- the harness path: cached, parallel ------------------------------------------------------

@pytest.fixture
def se3_samples():
    return sample(Case("SE3", "V_inv"), n=24, seed=0)


def test_the_harness_path_is_the_reference_at_the_indices(tmp_path, se3_samples):
    idx = np.array([3, 0, 17, 5])
    got = tr.condition_numbers(se3_samples, idx, cache_dir=tmp_path, progress=False)
    want = condition_numbers("SE3", "V_inv", [a[idx] for a in se3_samples.inputs])
    np.testing.assert_array_equal(got, want)


def test_the_cache_hits_then_recomputes_a_corrupt_entry(tmp_path, se3_samples):
    idx = np.arange(0, 24, 3)
    cache = tr.ConditionCache(tmp_path)
    first = tr.condition_numbers(se3_samples, idx, cache=cache, progress=False)
    assert cache.stats["miss"] == 1 and cache.stats["stored"] == 1
    (path,) = (tmp_path / "condition").glob("*.npz")

    second = tr.ConditionCache(tmp_path)
    again = tr.condition_numbers(se3_samples, idx, cache=second, progress=False)
    assert second.stats["hit"] == 1 and second.stats["stored"] == 0
    np.testing.assert_array_equal(first, again)
    assert tr.condition_numbers(se3_samples, idx[:-1], cache=second,
                                progress=False).shape == (len(idx) - 1,)
    assert second.stats["miss"] == 1  # other indices: another entry

    path.write_bytes(path.read_bytes()[:100])  # truncated
    third = tr.ConditionCache(tmp_path)
    redone = tr.condition_numbers(se3_samples, idx, cache=third, progress=False)
    assert third.stats["corrupt"] == 1 and third.stats["stored"] == 1
    np.testing.assert_array_equal(first, redone)

    # a valid file whose values were tampered with fails its checksum
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["kappa"] = arrays["kappa"] + 1.0
    np.savez(path.with_suffix(""), **arrays)  # np.savez appends .npz
    fourth = tr.ConditionCache(tmp_path)
    np.testing.assert_array_equal(
        tr.condition_numbers(se3_samples, idx, cache=fourth, progress=False), first)
    assert fourth.stats["corrupt"] == 1


def test_a_stale_entry_is_recomputed(tmp_path, se3_samples, monkeypatch):
    idx = np.arange(4)
    tr.condition_numbers(se3_samples, idx, cache_dir=tmp_path, progress=False)
    monkeypatch.setattr(tr, "CONDITION_FORMAT", tr.CONDITION_FORMAT + 1)
    cache = tr.ConditionCache(tmp_path)
    tr.condition_numbers(se3_samples, idx, cache=cache, progress=False)
    assert cache.stats["stale"] == 1 and cache.stats["stored"] == 1
    assert cache.key(se3_samples, idx)["step_bits"] == STEP_BITS


def test_the_pool_gives_the_same_values(tmp_path, se3_samples, pool):
    serial = tr.condition_numbers(se3_samples, use_cache=False, progress=False)
    parallel = tr.condition_numbers(se3_samples, use_cache=False, executor=pool, chunk_size=5,
                                    progress=False)
    np.testing.assert_array_equal(serial, parallel)


def test_runner_condition_uses_the_derivative(tmp_path):
    """``runner.condition`` at a near-2π V⁻¹ point gives the derivative's κ, not a two-ulp
    difference's."""
    from verify import runner
    from verify.gate import CaseResult

    x = [float.fromhex(h) for h in ("0x1.e57183d1aec17p+1", "0x1.0fc08465ad773p+2",
                                    "-0x1.543d21eda84c1p+1", "0x0.0000000000002p-1022",
                                    "0x1.910a45bc2a917p-16", "0x0.0000000000002p-1022")]
    case = Case("SE3", "V_inv", "float64", NOTE)
    s = from_inputs(case, [np.array([x])])
    cr = runner.CaseRun(case, CaseResult("SE3", "V_inv", "float64"), s)
    kappa = runner.condition(cr, cache_dir=tmp_path)
    assert kappa[0] == pytest.approx(mp_kappa("V_inv", x), rel=0.1)
    assert list((tmp_path / "condition").glob("*.npz"))
