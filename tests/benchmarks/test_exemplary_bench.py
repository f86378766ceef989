"""Throughput of the exemplary beside scipy and the memory-copy floor: SO(3), S³ and SE(3)
Exp and Log on 10⁵ points, float64 and float32 (``make bench``, or
``pytest tests/benchmarks/test_exemplary_bench.py --benchmark-only``).

One benchmark group per (op, dtype) holds three benchmarks on the same inputs, median of 7
rounds of one call each (after a warm-up round):

``exemplary``  the ``verify.exemplary`` op on the (n, k) batch, returning (n, m) in the input's
               dtype (float32 is computed as ``verify.exemplary._wide`` says). SO(3) and S³
               Exp run in the exemplary's C kernel (``verify.exemplary.native``, ``make
               native``) at the best instruction-set level the CPU has; skipped unbuilt.
``exemplary-numpy``  SO(3) and S³ Exp by numpy's path (``exp_numpy``, the same bits: what
               runs from a wheel).
``scipy``      scipy 1.17's nearest equivalent, returning the same numbers (checked below to a
               loose tolerance on generic points) in its own layout:

               SO3 exp   ``Rotation.from_rotvec(φ).as_matrix()``            (n, 3, 3)
               SO3 log   ``Rotation.from_matrix(R, assume_valid=True).as_rotvec()`` from R as
                         (n, 3, 3), a view of our (n, 9)
               S3 exp    ``Rotation.from_rotvec(φ).as_quat(scalar_first=True)``  (n, 4) wxyz
               S3 log    ``Rotation.from_quat(q, scalar_first=True).as_rotvec()``
               SE3 exp   ``RigidTransform.from_exp_coords([φ, ρ]).as_matrix()``  (n, 4, 4);
                         scipy's exponential coordinates are ours, rotation vector first
               SE3 log   ``RigidTransform.from_components(t, Rotation.from_matrix(R,
                         assume_valid=True)).as_exp_coords()`` ([φ, ρ]); R and t are views
                         of our (n, 16)

               ``assume_valid=True`` skips scipy's re-orthogonalisation, which the exemplary
               does not do either (measured here: the default ``Rotation.from_matrix`` makes
               SO3 log 2.2× slower in float64, 9.7× in float32; ``RigidTransform.from_matrix``
               makes SE3 log 0.8× the time in float64, 2.8× in float32). The (n, 3, 3) and
               (n, 4, 4) results reshape to ours as views,
               at no cost. scipy computes in float64 whatever the input: for float32 it is
               given the float32 batch and returns float64 (a float32 caller would still pay an
               ``astype``, not timed here).
``copy``       ``np.copyto`` into an array the size and dtype of the exemplary's output from
               another: the memory traffic any op that writes its result must pay at least.

Each benchmark checks its result (shape, finite); the exemplary's and scipy's also agree on
the generic points, θ in [10⁻³, π − 10⁻³], to 10⁻⁹ (float64) or 10⁻⁴ (float32). The README's
"Speed of the exemplary" table quotes the medians of one run's ``--benchmark-json``.

The angles: 90 % uniform in [0, π), 5 % near 0 (10⁻¹² to 10⁻²) and 5 % near π (π − 10⁻¹² to
π − 10⁻²), axes uniform on the sphere; SE(3)'s ρ standard normal.
"""

from __future__ import annotations

import numpy as np
import pytest

scipy_transform = pytest.importorskip("scipy.spatial.transform")

from verify.exemplary import native, s3, se3, so3  # noqa: E402

N = 100_000
ROUNDS = 7
Rotation = scipy_transform.Rotation
RigidTransform = scipy_transform.RigidTransform


def rotation_vectors(rng: np.random.Generator, n: int) -> np.ndarray:
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    theta = rng.uniform(0, np.pi, n)
    k = n // 20
    theta[:k] = 10.0 ** rng.uniform(-12, -2, k)
    theta[k:2 * k] = np.pi - 10.0 ** rng.uniform(-12, -2, k)
    return axis * rng.permutation(theta)[:, None]


@pytest.fixture(scope="module")
def batches():
    rng = np.random.default_rng(2026)
    phi = rotation_vectors(rng, N)
    tau = np.concatenate([phi, rng.normal(size=(N, 3))], axis=1)
    theta = np.linalg.norm(phi, axis=1)
    out = {"generic": (theta > 1e-3) & (theta < np.pi - 1e-3)}
    for dtype in (np.float64, np.float32):
        p, t = phi.astype(dtype), tau.astype(dtype)
        out[dtype] = {"phi": p, "tau": t, "R": so3.exp(p), "q": s3.exp(p), "X": se3.exp(t)}
    return out


def _scipy_se3_log(x: np.ndarray) -> np.ndarray:
    m = x.reshape(-1, 4, 4)
    r = Rotation.from_matrix(m[:, :3, :3], assume_valid=True)
    return RigidTransform.from_components(m[:, :3, 3], r).as_exp_coords()


# op: (input key, exemplary, scipy on the same array)
OPS = {
    "SO3.exp": ("phi", so3.exp, lambda p: Rotation.from_rotvec(p).as_matrix()),
    "SO3.log": ("R", so3.log,
                lambda r: Rotation.from_matrix(r.reshape(-1, 3, 3), assume_valid=True).as_rotvec()),
    "S3.exp": ("phi", s3.exp, lambda p: Rotation.from_rotvec(p).as_quat(scalar_first=True)),
    "S3.log": ("q", s3.log, lambda q: Rotation.from_quat(q, scalar_first=True).as_rotvec()),
    "SE3.exp": ("tau", se3.exp, lambda t: RigidTransform.from_exp_coords(t).as_matrix()),
    "SE3.log": ("X", se3.log, _scipy_se3_log),
}
WIDTH = {"SO3.exp": 9, "SO3.log": 3, "S3.exp": 4, "S3.log": 3, "SE3.exp": 16, "SE3.log": 6}
TOLERANCE = {np.float64: 1e-9, np.float32: 1e-4}


def _timed(benchmark, fn, *args):
    return benchmark.pedantic(fn, args=args, rounds=ROUNDS, iterations=1, warmup_rounds=1)


NUMPY_PATH = {"SO3.exp": so3.exp_numpy, "S3.exp": s3.exp_numpy}
"""The ops the exemplary's C kernel runs (``verify.exemplary.native``, ``make native``), and
numpy's path for them (the same bits: what runs from a wheel, or with ``LIEVERIFY_NATIVE=0``)."""


@pytest.mark.parametrize("side", ["exemplary", "exemplary-numpy", "scipy", "copy"])
@pytest.mark.parametrize("dtype", [np.float64, np.float32], ids=["float64", "float32"])
@pytest.mark.parametrize("op", list(OPS))
def test_exemplary_beside_scipy(benchmark, batches, op, dtype, side):
    key, exemplary, scipy_op = OPS[op]
    x = batches[dtype][key]
    benchmark.group = f"{op} {np.dtype(dtype).name} 1e5"
    benchmark.extra_info.update(points=N, side=side, op=op, dtype=np.dtype(dtype).name)
    if side == "exemplary-numpy":
        if op not in NUMPY_PATH:
            pytest.skip(f"{op}: the exemplary has only numpy's path")
        exemplary, side = NUMPY_PATH[op], "exemplary"
    elif side == "exemplary" and op in NUMPY_PATH and not native.available():
        pytest.skip("the exemplary's C kernel is not built (make native)")
    if side == "copy":
        src = np.ones((N, WIDTH[op]), dtype=dtype)
        dst = np.empty_like(src)
        _timed(benchmark, np.copyto, dst, src)
        assert (dst == 1).all()
        return
    out = _timed(benchmark, exemplary if side == "exemplary" else scipy_op, x)
    out = np.asarray(out).reshape(N, -1)
    assert out.shape == (N, WIDTH[op]) and np.isfinite(out).all()
    if side == "exemplary":
        assert out.dtype == dtype
        theirs = np.asarray(scipy_op(x), dtype=np.float64).reshape(N, -1)
        generic = batches["generic"]
        np.testing.assert_allclose(out[generic], theirs[generic], rtol=0,
                                   atol=TOLERANCE[dtype])
