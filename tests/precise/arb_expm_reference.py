"""An independent reference for the Arb backend's tests: mpmath expm/logm of the Lie-algebra
matrix (and plain mpmath matrix algebra), written separately from reference.precise.

Values are in the convention's layout, like reference.ops. Everything here runs at the caller's
mpmath precision.
"""

from __future__ import annotations

import functools

import mpmath as mp

from reference.conventions import Convention

PERM = {"SE2": [1, 2, 0], "SE3": [3, 4, 5, 0, 1, 2], "Sim3": [3, 4, 5, 0, 1, 2, 6]}


def to_internal(group: str, conv: Convention, tau):
    tau = [mp.mpf(x) for x in tau]
    if conv.tangent_order == "rho_phi" and group in PERM:
        out = [None] * len(tau)
        for slot, k in enumerate(PERM[group]):
            out[k] = tau[slot]
        return out
    return tau


def from_internal(group: str, conv: Convention, tau):
    if conv.tangent_order == "rho_phi" and group in PERM:
        return [tau[k] for k in PERM[group]]
    return list(tau)


def jac_out(group: str, conv: Convention, m):
    n = m.rows
    p = PERM[group] if conv.tangent_order == "rho_phi" and group in PERM else list(range(n))
    return [m[p[i], p[j]] for i in range(n) for j in range(n)]


def skew(v):
    x, y, z = v
    return mp.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def hat(group: str, conv: Convention, tau):
    """The Lie-algebra matrix of an internal-order tangent."""
    if group == "SO2":
        return mp.matrix([[0, -tau[0]], [tau[0], 0]])
    if group in ("SO3", "S3"):
        return skew(tau)
    if group == "SE2":
        th, x, y = tau
        return mp.matrix([[0, -th, x], [th, 0, y], [0, 0, 0]])
    m = mp.zeros(4, 4)
    s = skew(tau[:3])
    for i in range(3):
        for j in range(3):
            m[i, j] = s[i, j]
        m[i, 3] = tau[3 + i]
    if group == "Sim3":
        if conv.sim3_matrix == "sR_t_1":
            for i in range(3):
                m[i, i] += tau[6]
        else:
            m[3, 3] = -tau[6]
    return m


def vee(group: str, conv: Convention, m):
    if group == "SO2":
        return [m[1, 0]]
    if group in ("SO3", "S3"):
        return [m[2, 1], m[0, 2], m[1, 0]]
    if group == "SE2":
        return [m[1, 0], m[0, 2], m[1, 2]]
    out = [m[2, 1], m[0, 2], m[1, 0], m[0, 3], m[1, 3], m[2, 3]]
    if group == "Sim3":
        out.append(m[0, 0] if conv.sim3_matrix == "sR_t_1" else -m[3, 3])
    return out


def dof(group: str) -> int:
    return {"SO2": 1, "SE2": 3, "SO3": 3, "S3": 3, "SE3": 6, "Sim3": 7}[group]


def ad(group: str, conv: Convention, tau):
    n = dof(group)
    x = hat(group, conv, tau)
    m = mp.zeros(n, n)
    for i in range(n):
        e = [0] * n
        e[i] = 1
        ei = hat(group, conv, e)
        c = vee(group, conv, x * ei - ei * x)
        for r in range(n):
            m[r, i] = c[r]
    return m


def series_jacobian(a):
    """Σ aⁿ/(n+1)! summed until the terms vanish at the working precision."""
    n = a.rows
    total = mp.eye(n)
    term = mp.eye(n)
    k = 1
    while True:
        term = term * a / (k + 1)
        total += term
        if mp.mnorm(term, 1) < mp.mpf(2) ** (-mp.mp.prec - 20):
            return total
        k += 1


def quat_of_rotvec(phi):
    th = mp.sqrt(sum(x * x for x in phi))
    if th == 0:
        return [mp.mpf(1), mp.mpf(0), mp.mpf(0), mp.mpf(0)]
    return [mp.cos(th / 2)] + [mp.sin(th / 2) / th * x for x in phi]


def rot_of_quat(q):
    n = mp.sqrt(sum(x * x for x in q))
    w, x, y, z = (c / n for c in q)
    return mp.matrix([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def q_in(conv: Convention, q):
    q = [mp.mpf(x) for x in q]
    return q if conv.quaternion_order == "wxyz" else [q[3], q[0], q[1], q[2]]


def q_out(conv: Convention, q):
    return list(q) if conv.quaternion_order == "wxyz" else [q[1], q[2], q[3], q[0]]


def quat_form(group: str, conv: Convention) -> bool:
    return group in ("SE3", "Sim3") and conv.rotation_form == "quaternion"


def element_matrix(group: str, conv: Convention, flat):
    """The homogeneous matrix of a flat element (quaternion forms included)."""
    if group == "S3":
        return rot_of_quat(q_in(conv, flat))
    if quat_form(group, conv):
        r = rot_of_quat(q_in(conv, flat[:4]))
        m = mp.eye(4)
        s = mp.mpf(flat[7]) if group == "Sim3" else mp.mpf(1)
        for i in range(3):
            for j in range(3):
                m[i, j] = r[i, j] * (s if group == "Sim3" and conv.sim3_matrix == "sR_t_1" else 1)
            m[i, 3] = mp.mpf(flat[4 + i])
        if group == "Sim3" and conv.sim3_matrix == "R_t_sinv":
            m[3, 3] = 1 / s
        return m
    n = int(round(len(flat) ** 0.5))
    return mp.matrix([[mp.mpf(flat[i * n + j]) for j in range(n)] for i in range(n)])


def rot_dim(group: str) -> int:
    return 2 if group in ("SO2", "SE2") else 3


def polar(m):
    return m * mp.inverse(mp.sqrtm(m.T * m))


def exp(group: str, conv: Convention, tau):
    t = to_internal(group, conv, tau)
    if group == "S3":
        return q_out(conv, quat_of_rotvec(t))
    e = mp.expm(hat(group, conv, t))
    if quat_form(group, conv):
        out = q_out(conv, quat_of_rotvec(t[:3])) + [e[i, 3] for i in range(3)]
        return out + ([mp.exp(t[6])] if group == "Sim3" else [])
    return [e[i, j] for i in range(e.rows) for j in range(e.cols)]


def log(group: str, conv: Convention, flat):
    """Principal logm of the element with its rotation block replaced by its polar factor."""
    if group == "S3":
        q = q_in(conv, flat)
        n = mp.sqrt(sum(x * x for x in q))
        q = [x / n for x in q]
        if q[0] < 0:
            q = [-x for x in q]
        v = mp.sqrt(sum(x * x for x in q[1:]))
        if v == 0:
            return [mp.mpf(0)] * 3
        th = 2 * mp.atan2(v, q[0])
        return [th / v * x for x in q[1:]]
    lg = mp.logm(projected(group, conv, flat))
    lg = mp.matrix([[mp.re(lg[i, j]) for j in range(lg.cols)] for i in range(lg.rows)])
    return from_internal(group, conv, vee(group, conv, lg))


def projected(group: str, conv: Convention, flat):
    """The element matrix with its rotation block replaced by the block's polar factor."""
    m = element_matrix(group, conv, flat)
    k = rot_dim(group)
    block = mp.matrix([[m[i, j] for j in range(k)] for i in range(k)])
    scale = mp.mpf(1)
    if group == "Sim3" and conv.sim3_matrix == "sR_t_1":
        scale = mp.cbrt(mp.det(block))
    q = polar(block / scale) * scale
    for i in range(k):
        for j in range(k):
            m[i, j] = q[i, j]
    return m


def log_checked(group: str, conv: Convention, flat, start):
    """The principal log, checked: one Newton step from the double-double ``start`` (the
    value under test, ~2⁻¹⁰⁶ accurate, so one step reaches the working precision), then the
    residual max |expm(τ^) − X| of the result, which the caller bounds."""
    return log_newton(group, conv, flat, start, iterations=1)


def log_newton(group: str, conv: Convention, flat, start, iterations: int = 3):
    """The root τ of expm(τ^) = projected element nearest ``start``, by Gauss–Newton with a
    forward-difference Jacobian (mpmath's logm is unreliable at θ near π). Returns τ in the
    convention's order and the final residual max |expm(τ^) − X|."""
    target = projected(group, conv, flat)
    tau = to_internal(group, conv, start)
    n = len(tau)
    h = mp.mpf(10) ** (-mp.mp.dps // 2)

    def f(t):
        e = mp.expm(hat(group, conv, t)) - target
        return mp.matrix([e[i, j] for i in range(e.rows) for j in range(e.cols)])

    for _ in range(iterations):
        f0 = f(tau)
        jac = mp.zeros(len(f0), n)
        for j in range(n):
            t = list(tau)
            t[j] += h
            col = (f(t) - f0) / h
            for i in range(len(f0)):
                jac[i, j] = col[i]
        step = mp.lu_solve(jac.T * jac, jac.T * f0)
        tau = [a - b for a, b in zip(tau, step)]
    residual = max(abs(x) for x in f(tau))
    return from_internal(group, conv, tau), residual


@functools.lru_cache(maxsize=512)
def _series(group: str, conv: Convention, tau: tuple, side: str, dps: int):
    t = to_internal(group, conv, tau)
    a = ad("SO3" if group == "S3" else group, conv, t)
    return series_jacobian(a if side == "l" else -a)


def jacobian(group: str, conv: Convention, tau, side: str, inverse: bool):
    j = _series(group, conv, tuple(float(x) for x in tau), side, mp.mp.dps)
    if inverse:
        j = mp.inverse(j)
    return jac_out(group, conv, j)


def group_inverse_matrix(group: str, conv: Convention, m):
    """The inverse by the group formula (transpose of the rotation block)."""
    k = rot_dim(group)
    n = m.rows
    block = mp.matrix([[m[i, j] for j in range(k)] for i in range(k)])
    t = mp.matrix([m[i, n - 1] for i in range(k)])
    corner = m[n - 1, n - 1]
    if group == "Sim3" and conv.sim3_matrix == "sR_t_1":
        s2 = mp.cbrt(mp.det(block)) ** 2
        bi = block.T / s2
        ti = -(bi * t)
        ci = mp.mpf(1)
    else:
        bi = block.T
        ti = -(bi * t) / corner
        ci = 1 / corner
    out = mp.zeros(n, n)
    for i in range(k):
        for j in range(k):
            out[i, j] = bi[i, j]
        out[i, n - 1] = ti[i]
    out[n - 1, n - 1] = ci
    return out


def adjoint(group: str, conv: Convention, flat):
    if group == "S3":
        r = rot_of_quat(q_in(conv, flat))
        return [r[i, j] for i in range(3) for j in range(3)]
    m = element_matrix(group, conv, flat)
    if group in ("SO2", "SO3"):
        mi = m.T
    else:
        mi = group_inverse_matrix(group, conv, m)
    n = dof(group)
    out = mp.zeros(n, n)
    for i in range(n):
        e = [0] * n
        e[i] = 1
        c = vee(group, conv, m * hat(group, conv, e) * mi)
        for r in range(n):
            out[r, i] = c[r]
    return jac_out(group, conv, out)


def act(group: str, conv: Convention, flat, p):
    m = element_matrix(group, conv, flat)
    p = [mp.mpf(x) for x in p]
    if group in ("SO2", "SO3", "S3"):
        return list(m * mp.matrix(p))
    h = m * mp.matrix(p + [1])
    return [h[i] / h[len(p)] for i in range(len(p))]


def V(group: str, conv: Convention, tau):
    """t = W ρ, column by column: the top-right of expm of the algebra matrix with ρ = e_i."""
    t = to_internal(group, conv, tau)
    cols = []
    for i in range(3):
        e = list(t)
        e[3:6] = [0, 0, 0]
        e[3 + i] = 1
        x = mp.expm(hat(group, conv, e))
        cols.append([x[r, 3] for r in range(3)])
    return [cols[j][i] for i in range(3) for j in range(3)]


def qmul(p, q):
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return [
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    ]


def _flat_out(group: str, conv: Convention, m, q=None, s=None):
    if q is not None and group == "S3":
        return q_out(conv, q)
    if q is not None:
        out = q_out(conv, q) + [m[i, 3] for i in range(3)]
        return out + ([s] if group == "Sim3" else [])
    return [m[i, j] for i in range(m.rows) for j in range(m.cols)]


def compose(group: str, conv: Convention, a, b):
    if group == "S3":
        return q_out(conv, qmul(q_in(conv, a), q_in(conv, b)))
    m = element_matrix(group, conv, a) * element_matrix(group, conv, b)
    if quat_form(group, conv):
        q = qmul(q_in(conv, a[:4]), q_in(conv, b[:4]))
        s = mp.mpf(a[7]) * mp.mpf(b[7]) if group == "Sim3" else None
        return _flat_out(group, conv, m, q, s)
    return _flat_out(group, conv, m)


def inverse(group: str, conv: Convention, a):
    if group == "S3":
        q = q_in(conv, a)
        return q_out(conv, [q[0], -q[1], -q[2], -q[3]])
    m = element_matrix(group, conv, a)
    if group in ("SO2", "SO3"):
        return _flat_out(group, conv, m.T)
    mi = group_inverse_matrix(group, conv, m)
    if quat_form(group, conv):
        q = q_in(conv, a[:4])
        s = 1 / mp.mpf(a[7]) if group == "Sim3" else None
        return _flat_out(group, conv, mi, [q[0], -q[1], -q[2], -q[3]], s)
    return _flat_out(group, conv, mi)


def to_quaternion(conv: Convention, flat):
    """Shepperd's method on the polar factor: the largest of 4w², 4x², 4y², 4z² first."""
    q = projected("SO3", conv, flat)
    tr = q[0, 0] + q[1, 1] + q[2, 2]
    squares = [1 + tr, 1 + q[0, 0] - q[1, 1] - q[2, 2], 1 - q[0, 0] + q[1, 1] - q[2, 2],
               1 - q[0, 0] - q[1, 1] + q[2, 2]]
    k = max(range(4), key=lambda i: squares[i])
    big = mp.sqrt(squares[k]) / 2
    # 4·(products of pairs) from the off-diagonal entries
    pairs = {
        (0, 1): q[2, 1] - q[1, 2], (0, 2): q[0, 2] - q[2, 0], (0, 3): q[1, 0] - q[0, 1],
        (1, 2): q[0, 1] + q[1, 0], (1, 3): q[0, 2] + q[2, 0], (2, 3): q[1, 2] + q[2, 1],
    }
    out = [mp.mpf(0)] * 4
    out[k] = big
    for i in range(4):
        if i != k:
            out[i] = pairs[(min(i, k), max(i, k))] / (4 * big)
    if out[0] < 0:
        out = [-x for x in out]
    return q_out(conv, out)


def from_quaternion(conv: Convention, q):
    r = rot_of_quat(q_in(conv, q))
    return [r[i, j] for i in range(3) for j in range(3)]


def euler_rotation(axes, angles):
    """R_i(α) R_j(β) R_k(γ) as expm of each angle's hat matrix (the series, not cos/sin)."""
    out = mp.eye(3)
    for axis, theta in zip(axes, angles):
        v = [mp.mpf(0)] * 3
        v[axis] = mp.mpf(theta)
        out = out * mp.expm(skew(v))
    return out


def euler_newton(axes, flat, start, *, locked: bool, iterations: int = 2):
    """The Euler angles nearest ``start`` whose rotation is the polar factor of ``flat``, by
    Gauss–Newton with a forward-difference Jacobian; at the lock γ stays 0 and only α, β move.
    Returns the angles and the final residual max |R(angles) − Q|."""
    target = polar(mp.matrix([[mp.mpf(flat[3 * i + j]) for j in range(3)] for i in range(3)]))
    angles = [mp.mpf(a) for a in start]
    free = [0, 1] if locked else [0, 1, 2]
    h = mp.mpf(10) ** (-mp.mp.dps // 2)

    def f(a):
        e = euler_rotation(axes, a) - target
        return mp.matrix([e[i, j] for i in range(3) for j in range(3)])

    for _ in range(iterations):
        f0 = f(angles)
        jac = mp.zeros(9, len(free))
        for c, j in enumerate(free):
            a = list(angles)
            a[j] += h
            col = (f(a) - f0) / h
            for i in range(9):
                jac[i, c] = col[i]
        step = mp.lu_solve(jac.T * jac, jac.T * f0)
        for c, j in enumerate(free):
            angles[j] -= step[c]
    return angles, max(abs(x) for x in f(angles))
