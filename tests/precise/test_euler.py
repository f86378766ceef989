"""Euler angles in the reference: the sequences' relabelling, the lock, the canonical ranges,
and the names (``reference.euler``, ``reference.precise.euler``, ``reference.precise.mp.euler``).
The values at the sampler's points are checked against an independent expm path in
``test_arb_against_expm.py`` and between the backends in ``test_crosscheck_arb.py``."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference import euler, ops
from reference.precise import Status, evaluate
from reference.precise.mp.euler import from_euler as mp_from_euler


def _axis(axis: int, theta):
    c, s = mpmath.cos(theta), mpmath.sin(theta)
    m = mpmath.eye(3)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


@pytest.mark.parametrize("name", euler.SEQUENCES)
@given(angles=st.lists(st.floats(-4, 4), min_size=3, max_size=3))
@settings(max_examples=15, deadline=None)
def test_every_sequence_is_a_relabelled_xyz_or_xyx(name, angles):
    seq = euler.sequence(name)
    with mpmath.workdps(40):
        r = mp_from_euler(name, angles)
        m = euler.relabel(seq, [r[3 * i:3 * i + 3] for i in range(3)])
        a, b, c = (mpmath.mpf(x) for x in angles)
        base = _axis(0, a) * _axis(1, b) * (_axis(0, c) if seq.proper
                                            else _axis(2, seq.third_sign * c))
        assert max(abs(m[i][j] - base[i, j]) for i in range(3) for j in range(3)) < 1e-35


def test_an_extrinsic_sequence_is_the_reversed_name_with_the_angles_reversed():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(7)
    a = rng.uniform(-3, 3, (20, 3))
    for name in euler.SEQUENCES:
        ours = evaluate("SO3", f"from_euler_{euler.extrinsic(name)}", [a[:, ::-1].copy()])
        theirs = Rotation.from_euler(name, a).as_matrix().reshape(-1, 9)  # lower case: extrinsic
        assert np.max(np.abs(ours.rounded - theirs)) < 8 * 2.0**-52, name
        intrinsic = Rotation.from_euler(name.upper(), a).as_matrix().reshape(-1, 9)
        same = evaluate("SO3", f"from_euler_{name}", [a])
        assert np.max(np.abs(same.rounded - intrinsic)) < 8 * 2.0**-52, name


def _lock_matrix(name: str, alpha: float, beta: float) -> np.ndarray:
    """The rounded R at (α, β, 0) with its lock entries put exactly on the lock."""
    seq = euler.sequence(name)
    r = evaluate("SO3", f"from_euler_{name}", [np.array([[alpha, beta, 0.0]])]).rounded.copy()
    zeros, (a, b) = euler.lock_entries(seq)
    for i, j in zeros:
        r[0, 3 * i + j] = 0.0
    r[0, 3 * a + b] = np.sign(r[0, 3 * a + b])
    return r


@pytest.mark.parametrize("name", euler.SEQUENCES)
@pytest.mark.parametrize("backend", ["arb", "mpmath"])
def test_at_the_lock_gamma_is_zero_and_beta_exactly_the_lock(name, backend):
    seq = euler.sequence(name)
    for lock in seq.locks:
        r = _lock_matrix(name, 0.7, lock)
        assert euler.at_lock(seq, r.reshape(3, 3))
        t = evaluate("SO3", f"to_euler_{name}", [r], backend=backend)
        assert t.status[0] == Status.CERTIFIED
        alpha, beta, gamma = t.hi[0] + t.lo[0]
        assert t.hi[0, 2] == 0 and t.lo[0, 2] == 0
        with mpmath.workdps(40):
            exact = mpmath.mpf(float(t.hi[0, 1])) + mpmath.mpf(float(t.lo[0, 1]))
            assert abs(exact - mpmath.mpf(lock if lock in (0.0,) else
                                          (mpmath.pi / 2 * (1 if lock > 0 else -1)
                                           if not seq.proper else mpmath.pi))) < 1e-30
        # α rebuilds the rotation: the first angle's rotation alone is what is left
        assert abs(alpha - 0.7) < 1e-15


@pytest.mark.parametrize("name", ["zyx", "zxz"])
def test_a_matrix_a_hair_off_the_lock_is_decomposed_without_the_lock_rule(name):
    """Exact zeros decide the lock; 1e-300 away from it the decomposition is unique (each
    atan2 decided by more precision), the same in both backends."""
    seq = euler.sequence(name)
    r = _lock_matrix(name, 0.7, seq.locks[0])
    zeros, _ = euler.lock_entries(seq)
    i, j = zeros[0]
    r[0, 3 * i + j] = 1e-300
    assert not euler.at_lock(seq, r.reshape(3, 3))
    arb = evaluate("SO3", f"to_euler_{name}", [r])
    mp = evaluate("SO3", f"to_euler_{name}", [r], backend="mpmath")
    assert arb.status[0] == mp.status[0] == Status.CERTIFIED
    assert np.array_equal(arb.rounded, mp.rounded)


def test_canonical_ranges_and_names_are_data():
    assert euler.ranges(euler.sequence("zyx")) == ((-math.pi, math.pi),
                                                   (-math.pi / 2, math.pi / 2),
                                                   (-math.pi, math.pi))
    assert euler.ranges(euler.sequence("zxz"))[1] == (0.0, math.pi)
    assert euler.ranges(euler.sequence("zyx"), "first_in_0_pi")[0] == (0.0, math.pi)
    with pytest.raises(euler.EulerSequenceError, match="'zyy'.*known: xyz, xzy"):
        euler.sequence("zyy")
    with pytest.raises(euler.EulerSequenceError, match="unknown Euler range 'wide'"):
        euler.ranges(euler.sequence("zyx"), "wide")
    with pytest.raises(ops.UnknownOpError, match="to_euler_zyy"):
        ops.op("SO3", "to_euler_zyy")
    assert len([o for (g, o) in ops.OPS if "euler" in o]) == 24


def test_a_reflection_is_refused_by_to_euler():
    r = np.diag([1.0, 1.0, -1.0]).reshape(1, 9)
    for backend in ("arb", "mpmath"):
        with pytest.raises(ValueError, match="det"):
            evaluate("SO3", "to_euler_zyx", [r], backend=backend)
