"""Sample sets: determinism, regime coverage and density, float32, conventions, elements."""

import math

import numpy as np
import pytest

from reference import ops
from reference.conventions import Convention
from reference.precise import evaluate
from verify import sampling
from verify.sampling import Case, sample
from verify.sampling import regimes as rg
from verify.truth import sample_sets

TANGENT_OPS = [(g, "jl") for g in ops.GROUPS]
ROTATION_DIM = {"SO2": 1, "SE2": 1, "SO3": 3, "SE3": 3, "Sim3": 3, "S3": 3}


@pytest.mark.parametrize("group, op", TANGENT_OPS + [("SE3", "V")])
def test_same_seed_gives_bit_identical_inputs(group, op):
    a, b = sample(Case(group, op), seed=7), sample(Case(group, op), seed=7)
    assert all(x.tobytes() == y.tobytes() for x, y in zip(a.inputs, b.inputs))
    assert a.content_hash == b.content_hash and list(a.regimes) == list(b.regimes)
    c = sample(Case(group, op), seed=8)
    assert c.content_hash != a.content_hash
    assert not np.array_equal(c.inputs[0], a.inputs[0])


def test_element_inputs_are_deterministic_through_the_reference():
    case = Case("SE3", "compose")
    a, b = (sample_sets([(case, 40)], seed=3, use_cache=False, progress=False)[0]
            for _ in range(2))
    assert a.content_hash == b.content_hash
    assert all(np.array_equal(x, y) for x, y in zip(a.inputs, b.inputs))


def _per_decade(theta, lo_exp=-12):
    counts = {}
    for k in range(lo_exp, 0):
        counts[k] = int(np.sum((theta >= 10.0**k) & (theta < 10.0 ** (k + 1))))
    top = np.sum((theta >= 1) & (theta < math.pi))
    counts[0] = float(top / math.log10(math.pi))  # a partial decade: points per decade
    return counts


@pytest.mark.parametrize("dtype", ["float64", "float32"])
@pytest.mark.parametrize("group", list(ops.GROUPS))
def test_theta_has_twenty_points_per_decade_from_1e_12_up(group, dtype):
    s = sample(Case(group, "jl", dtype), seed=0)
    counts = _per_decade(s.theta)
    assert min(counts.values()) >= 20, counts


@pytest.mark.parametrize("group", list(ops.GROUPS))
def test_every_regime_is_covered(group):
    s = sample(Case(group, "exp"), seed=0)
    assert set(s.regimes) == {r.name for r in rg.ANGLE_REGIMES}
    if group in ("SE2", "SE3", "Sim3"):
        assert set(s.labels["translation"]) == {r.name for r in rg.TRANSLATION_REGIMES}
    if group == "Sim3":
        assert set(s.labels["lambda"]) == {r.name for r in rg.LAMBDA_REGIMES}
    # labels are what the values are, not what the sampler aimed at
    assert np.array_equal(s.regimes, rg.classify(s.theta, "float64"))


def test_even_a_small_sample_covers_every_regime():
    s = sample(Case("SO3", "exp"), n=8, seed=0)
    assert set(s.regimes) == {r.name for r in rg.ANGLE_REGIMES}


@pytest.mark.parametrize("dtype", ["float64", "float32"])
@pytest.mark.parametrize("group", ["SO2", "SO3"])
def test_ordinal_neighbourhoods_of_pi_and_two_pi_are_present(group, dtype):
    s = sample(Case(group, "exp", dtype), seed=0)
    # on coordinate axes (and in the plane) ‖φ‖ is exactly one float: compare as floats
    theta = set(s.theta.tolist())
    t = np.dtype(dtype).type
    for center, k in ((math.pi, 8), (2 * math.pi, 4)):
        up = down = t(center)
        assert float(up) in theta
        for _ in range(k):
            up, down = np.nextafter(up, t(np.inf)), np.nextafter(down, t(0))
            assert float(up) in theta and float(down) in theta, (center, up, down)


@pytest.mark.parametrize("group, op", [("SO3", "jl"), ("SE3", "exp"), ("Sim3", "jr_inv")])
def test_float32_sets_hold_float32_values(group, op):
    s = sample(Case(group, op, "float32"), seed=0)
    for x in s.inputs:
        assert x.dtype == np.float32
    s64 = sample(Case(group, op, "float64"), seed=0)
    assert s.n == s64.n
    # the float32 set is its own draw rounded once, not a float64 set read as float32
    assert not np.array_equal(s.inputs[0].astype(np.float64), s64.inputs[0])


def test_float32_element_inputs_are_float32_rounded_exp():
    case = Case("SO3", "log", "float32")
    s = sample_sets([(case, 30)], seed=1, use_cache=False, progress=False)[0]
    src = sampling.sources(case, 30, seed=1)[0]
    want = evaluate("SO3", "exp", list(src.inputs), dtype="float32").rounded
    assert s.inputs[0].dtype == np.float32 and np.array_equal(s.inputs[0], want)


@pytest.mark.parametrize("group, op", [("SE3", "compose"), ("SO3", "from_quaternion"),
                                       ("Sim3", "act"), ("S3", "log")])
def test_element_inputs_are_the_correctly_rounded_reference_exp(group, op):
    case = Case(group, op)
    s = sample_sets([(case, 30)], seed=2, use_cache=False, progress=False)[0]
    kinds = case.spec.inputs
    srcs = iter(sampling.sources(case, 30, seed=2))
    for kind, x in zip(kinds, s.inputs):
        if kind in ("element", "quaternion"):
            src = next(srcs)
            want = evaluate(src.case.group, "exp", list(src.inputs)).rounded
            assert np.array_equal(x, want)
        if kind == "point":
            assert set(s.labels["point"]) == {r.name for r in rg.TRANSLATION_REGIMES}


def test_compose_pairs_two_independent_elements_mixing_regimes():
    case = Case("SO3", "compose")
    s = sample_sets([(case, 60)], seed=0, use_cache=False, progress=False)[0]
    assert not np.array_equal(s.inputs[0], s.inputs[1])
    pairs = set(zip(s.labels["angle"], s.labels["angle.1"]))
    assert len(pairs) > 6  # not only same-regime pairs


@pytest.mark.parametrize("group", ["SE2", "SE3", "Sim3"])
def test_tangent_order_only_moves_columns(group):
    note = sample(Case(group, "jl"), seed=4).inputs[0]
    swapped = sample(Case(group, "jl", convention=Convention(tangent_order="rho_phi")),
                     seed=4).inputs[0]
    d, t = ROTATION_DIM[group], ops.group(group).space_dim
    assert np.array_equal(swapped[:, t:t + d], note[:, :d])
    assert np.array_equal(swapped[:, :t], note[:, d:d + t])
    assert np.array_equal(swapped[:, d + t:], note[:, d + t:])  # λ last in both


def test_axes_include_coordinate_and_near_coordinate_axes():
    s = sample(Case("SO3", "exp"), seed=0)
    phi = s.inputs[0][s.theta > 1e-150]  # squares stay normal
    u = np.abs(phi) / np.linalg.norm(phi, axis=1, keepdims=True)
    biggest = np.max(u, axis=1)
    assert np.sum(biggest == 1.0) >= 20  # exactly on an axis
    assert np.sum((biggest < 1.0) & (biggest > 1 - 1e-6)) >= 10  # just off one


def test_translation_scales_span_1e_6_to_1e6():
    s = sample(Case("SE3", "exp"), seed=0)
    rho = np.linalg.norm(s.inputs[0][:, 3:6], axis=1)
    nz = rho[rho > 0]
    assert nz.min() < 1e-5 and nz.max() > 1e5 and np.all(nz >= 1e-6 * (1 - 1e-12))
    assert np.all(nz <= 1e6 * (1 + 1e-12))


def test_hash_depends_on_every_bit_and_the_spec():
    s = sample(Case("SO3", "jl"), n=20, seed=0)
    x = s.inputs[0].copy()
    x.view(np.uint64)[5, 1] ^= 1
    t = sampling.SampleSet(s.case, (x,), s.regimes, s.labels, s.theta, s.seed, s.spec)
    assert t.content_hash != s.content_hash
    u = sampling.SampleSet(s.case, s.inputs, s.regimes, s.labels, s.theta, s.seed,
                           {**s.spec, "n": 21})
    assert u.content_hash != s.content_hash


def test_sample_sets_reject_wrong_shapes_and_sizes():
    with pytest.raises(ValueError, match="tangent input has float64"):
        sampling.SampleSet(Case("SO3", "jl"), (np.zeros((3, 4)),), np.array(["zero"] * 3))
    with pytest.raises(ValueError, match="at least 1"):
        sample(Case("SO3", "jl"), n=0)
    with pytest.raises(ops.UnknownOpError, match="'SO4'"):
        Case("SO4", "exp")
    with pytest.raises(ValueError, match="dtype 'float16'"):
        Case("SO3", "exp", "float16")


def test_default_counts_are_hundreds_per_op():
    counts = {k: sampling.default_count(*k) for k in ops.OPS}
    assert min(counts.values()) >= 300


@pytest.mark.parametrize("name", ["zyx", "xyz", "zxz", "yzy"])
@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_euler_inputs_cover_the_lock_from_1e_16_and_sit_exactly_on_it(name, dtype):
    from reference import euler
    from verify.sampling import draws

    seq = euler.sequence(name)
    s = sample(Case("SO3", f"from_euler_{name}", dtype))
    counts = {r: int((s.regimes == r).sum()) for r in set(s.regimes)}
    assert set(counts) == {"generic", "near_lock", "at_lock", "near_identity", "outside_range"}
    beta = s.inputs[0][:, 1].astype(np.float64)
    d = draws.lock_distance(seq, beta)
    near = s.regimes == "near_lock"
    lo = 1e-16 if dtype == "float64" else 1e-9  # float32 cannot come nearer than ≈ 4e-8
    assert d[near].max() <= 1e-2 and d[near].min() <= max(lo, 5e-8)
    assert np.all(d[s.regimes == "generic"] > 1e-2)
    lo_b, hi_b = seq.beta_range()
    out = s.regimes == "outside_range"
    assert np.all((beta[out] < lo_b) | (beta[out] > hi_b))
    rot = sample(Case("SO3", f"to_euler_{name}", dtype))
    lock = rot.regimes == "at_lock"
    assert lock.sum() >= 20
    for r in rot.inputs[0][lock].astype(np.float64):
        assert euler.at_lock(seq, r.reshape(3, 3))
    for r in rot.inputs[0][~lock][:50].astype(np.float64):
        assert not euler.at_lock(seq, r.reshape(3, 3))
    assert np.array_equal(rot.theta[lock], np.zeros(lock.sum()))
