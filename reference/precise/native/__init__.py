"""The closed forms of the certified reference, run in C for a batch of points.

The Python path evaluates a point as a few Python calls per ball operation
(``reference.precise.fused``: a compiled ``Program`` of the derived form, its coefficients by
``coeffs.at``, closed forms or exact series with a Cauchy tail). Here the same programs —
the same ``Program`` steps, the same coefficient programs with the same guard bits, the same
series with the same number of terms and the same tail bound, chosen by the same test
|θ| ≤ 2⁻⁶ on the ball — are translated into a tape of Arb calls (``Tape``) that the C module
``_arbkernel`` (``arbkernel.c``, built by ``make native`` against Debian's Arb) runs for every
point of a chunk, and hands back as the floats ``certify.run`` certifies: hi, lo and a radius.
Every step is an Arb ball operation (SE(3)'s V·ρ as products and sums where the Python path
takes an ``arb_mat`` product, so the radii may differ in their last bits, never the enclosure),
so each output encloses the exact value, and the certification is the Python path's own; where
the floats leave a component open (a value on a rounding boundary, an exact zero whose ball is
not exact, a radius below the float range), that point goes back to the Python path for this
precision (``certify.run``).

``kernel(group, op, convention)`` returns the ``Kernel`` of an op the tape covers, or None
(the Python path): SO(3) exp, jl, jr, jl_inv, jr_inv, S³ exp and SE(3) exp, jl, jr, jl_inv,
jr_inv, V, V⁻¹ (every op that is one closed form of the tangent). ``LIEVERIFY_NATIVE=0``
turns the tape off; ``available()`` says whether the module is built.
"""

from __future__ import annotations

import math
import os
from array import array
from collections.abc import Sequence
from functools import cache

import numpy as np

from reference.conventions import Convention
from reference.precise.compile import Program

# opcodes of arbkernel.c
_OPS = {name: k for k, name in enumerate(
    ["add", "sub", "mul", "div", "neg", "sqrt", "rsqrt", "inv", "pow", "powx", "sin_cos",
     "exp", "log", "atan", "tan", "cot", "sinh", "cosh", "tanh", "coth", "round", "const",
     "pi", "jump_if_large", "jump", "series", "copy"], start=1)}
_UNARY = ("sqrt", "rsqrt", "inv", "exp", "log", "atan", "tan", "cot", "sinh", "cosh", "tanh",
          "coth")

_module = None
_tried = False


def _load():
    global _module, _tried
    if not _tried:
        _tried = True
        try:
            from reference.precise.native import _arbkernel
        except ImportError:
            _arbkernel = None
        _module = _arbkernel
    return _module


def available() -> bool:
    """Is the C module built and not turned off (``LIEVERIFY_NATIVE=0``)?"""
    return os.environ.get("LIEVERIFY_NATIVE", "1") != "0" and _load() is not None


def version() -> tuple[str, str] | None:
    """(Arb, FLINT) versions the module was linked against, or None without it."""
    mod = _load()
    return mod.version() if mod is not None else None


class Tape:
    """Instructions over ball slots: slots 0..inputs−1 hold a point's inputs (exact floats),
    constants are made once per call (the prologue), the body runs once per point."""

    def __init__(self, inputs: int):
        self.inputs = inputs
        self.slots = inputs
        self.prologue: list[tuple[int, int, int, int, int]] = []
        self.body: list[tuple[int, int, int, int, int]] = []
        self.constants: list[tuple[str, str]] = []
        self._constant_slots: dict[tuple[int, int, int], int] = {}
        self.series: list[str] = []  # coefficient names, in series-index order

    def new(self) -> int:
        self.slots += 1
        return self.slots - 1

    def emit(self, op: str, dst: int = 0, a: int = 0, b: int = 0, extra: int = 0) -> int:
        self.body.append((_OPS[op], dst, a, b, extra))
        return len(self.body) - 1

    def constant(self, p: int, q: int, extra: int) -> int:
        """A slot holding p/q (π for q = 0) at the working precision + ``extra`` bits, as
        ``Program`` makes its constants: arb(p) / q."""
        key = (p, q, extra)
        if key not in self._constant_slots:
            slot = self.new()
            self.constants.append((str(p), str(q)))
            self.prologue.append((_OPS["const"], slot, len(self.constants) - 1, 0, extra))
            self._constant_slots[key] = slot
        return self._constant_slots[key]

    def _chain(self, op: str, args: Sequence[int], extra: int, dst: int | None = None) -> int:
        """a op b op c … left to right, as Python combines ``a + b + c``."""
        acc = args[0]
        for k, x in enumerate(args[1:]):
            last = k == len(args) - 2
            out = dst if (last and dst is not None) else self.new()
            self.emit(op, out, acc, x, extra)
            acc = out
        return acc

    def program(self, prog: Program, variables: Sequence[int], extra: int = 0) -> list[int]:
        """The slots of ``prog``'s outputs, its variables read from ``variables``, every step
        at the working precision + ``extra`` bits."""
        if len(variables) != len(prog.variables):
            raise ValueError(f"program of {len(prog.variables)} variables given "
                             f"{len(variables)} slots")
        names: dict[str, int] = {f"v{i}": s for i, s in enumerate(variables)}
        for k, (p, q) in enumerate(prog.constants):
            names[f"c{k}"] = self.constant(p, q, extra)
        for name, op, args, param in prog.steps:
            a = [names[x] for x in args]
            if op in ("add", "mul"):
                names[name] = self._chain(op, a, extra)
            elif op in _UNARY:
                names[name] = self.new()
                self.emit(op, names[name], a[0], 0, extra)
            elif op == "pow":
                names[name] = self.new()
                self.emit("pow", names[name], a[0], param, extra)
            elif op == "invpow":
                power = self.new()
                self.emit("pow", power, a[0], param, extra)
                names[name] = self.new()
                self.emit("inv", names[name], power, 0, extra)
            elif op == "powx":
                names[name] = self.new()
                self.emit("powx", names[name], a[0], a[1], extra)
            elif op == "sin_cos":
                sin, cos = self.new(), self.new()
                self.emit("sin_cos", sin, a[0], cos, extra)
                names[name] = -1
                names[name + ".0"], names[name + ".1"] = sin, cos
            elif op == "item":
                names[name] = names[f"{args[0]}.{param}"]
            else:  # pragma: no cover - Program's table and this one are kept together
                raise ValueError(f"no tape instruction for {op!r}")
        return [names[o] for o in prog.outputs]

    def norm(self, v: Sequence[int]) -> int:
        """‖v‖ as ``linalg.norm``: v₀v₀ + v₁v₁ + … (in that order), then its square root."""
        total = self.new()
        self.emit("mul", total, v[0], v[0])
        for x in v[1:]:
            sq = self.new()
            self.emit("mul", sq, x, x)
            self.emit("add", total, total, sq)
        root = self.new()
        self.emit("sqrt", root, total)
        return root

    def coefficients(self, names: Sequence[str], theta: int) -> list[int]:
        """The coefficients ``names`` at θ as ``coeffs.at``: where |θ| ≤ 2⁻⁶ over the whole
        ball, the exact series (its tail bound included) for those with a removable zero at
        0 and the closed forms of the rest, else every closed form; closed forms at the
        working precision + ``coeffs.GUARD_BITS``, then rounded to it."""
        from reference.precise import coeffs

        names = tuple(names)
        out = [self.new() for _ in names]
        near = tuple(n for n in names if coeffs._has_removable_zero(n))
        if not near:
            self._closed(names, names, out, theta)
            return out
        jump = self.emit("jump_if_large", 0, theta)
        for n in near:
            if n not in self.series:
                self.series.append(n)
            self.emit("series", out[names.index(n)], theta, self.series.index(n))
        rest = tuple(n for n in names if n not in near)
        if rest:
            self._closed(names, rest, out, theta)
        skip = self.emit("jump")
        self.body[jump] = (_OPS["jump_if_large"], len(self.body), theta, 0, 0)
        self._closed(names, names, out, theta)
        self.body[skip] = (_OPS["jump"], len(self.body), 0, 0, 0)
        return out

    def _closed(self, names, these, out, theta) -> None:
        from reference.precise import coeffs

        values = self.program(coeffs.program(tuple(these)), [theta], extra=coeffs.GUARD_BITS)
        for n, v in zip(these, values):
            self.emit("round", out[names.index(n)], v)

    def packed(self) -> tuple[bytes, bytes]:
        return (array("i", [x for ins in self.prologue for x in ins]).tobytes(),
                array("i", [x for ins in self.body for x in ins]).tobytes())


class Kernel:
    """One op on the tape: ``inputs`` floats per point in, the slots ``outputs`` out."""

    def __init__(self, name: str, tape: Tape, outputs: Sequence[int]):
        self.name = name
        self.tape = tape
        self.outputs = array("i", outputs).tobytes()
        self.m = len(outputs)
        self.prologue, self.body = tape.packed()

    def prepare(self) -> None:
        """Make what a first call needs (each series' Cauchy bound and its exact coefficients
        to the order the first precision can need), so that processes forked after this
        inherit it rather than each making it: a fresh pool's SO(3) Exp of 20 000 points
        0.128 → 0.095 s."""
        from reference.precise import certify, taylor

        if self.tape.series:
            self.series_data(certify.FIRST_PREC, np.array([taylor.R_MAX]))

    def series_data(self, bits: int, thetas: np.ndarray) -> list[tuple[bool, float, list[str]]]:
        """Each series' exact coefficients to the order ``taylor.order_for`` prepares for
        the largest |θ| ≤ 2⁻⁶ among ``thetas`` (floats of θ, a little above the balls'
        upper bounds), its evenness and its Cauchy bound rounded up to a float."""
        from reference.precise import taylor

        small = thetas[thetas <= taylor.R_MAX * (1 + 2.0**-30)]
        top = float(small.max()) * (1 + 2.0**-30) if small.size else 0.0
        top = min(top, taylor.R_MAX)
        log_r = math.log2(top) if top > 0 else -1075.0
        order = taylor.order_for(bits, log_r)
        data = []
        for name in self.tape.series:
            rationals = taylor._rationals(name, order, bits)
            even = all(c == 0 for c in rationals[1::2])
            m = math.nextafter(float(taylor.cauchy_bound(name)), math.inf)
            data.append((even, m, [f"{int(c.p)}/{int(c.q)}" for c in rationals]))
        return data

    def __call__(self, inputs: np.ndarray, bits: int,
                 digits: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                           list | None]:
        """(hi, lo, rad, exact, decimals) of every point of ``inputs`` (n, inputs; φ first) at
        ``bits``: the split of each output ball as ``ball.split_all`` makes it, whether the
        ball is exactly the float hi (an exact ball: an exact 0 or 1, which the floats'
        rounding test leaves to the balls), and with ``digits`` its midpoint's decimals as
        ``ball.decimal`` writes them."""
        x = np.ascontiguousarray(inputs, dtype=np.float64)
        n = x.shape[0]
        phi = x[:, :3]
        # |θ| a little above the exact norm, for the series' order (``series_data``)
        thetas = np.sqrt(np.einsum("ij,ij->i", phi, phi)) * (1 + 2.0**-40)
        hi = np.empty((n, self.m))
        lo = np.empty((n, self.m))
        rad = np.empty((n, self.m))
        exact = np.empty((n, self.m), dtype=np.uint8)
        text = _load().run(self.prologue, self.body, self.tape.slots, self.tape.constants,
                           self.series_data(bits, thetas) if self.tape.series else [],
                           x, self.tape.inputs, self.outputs, bits, hi, lo, rad, exact, digits)
        if text is not None:
            text = [text[i * self.m:(i + 1) * self.m] for i in range(n)]
        return hi, lo, rad, exact.view(bool), text


def _internal_slots(group: str, conv: Convention, size: int) -> list[int]:
    """The input slot of each internal tangent component (``layout.tangent_in``)."""
    from reference.precise.layout import tangent_perm

    perm = tangent_perm(group, conv)
    if perm is None:
        return list(range(size))
    slots = [0] * size
    for slot, internal in enumerate(perm):
        slots[internal] = slot
    return slots


def _form(tape: Tape, form, tangent: Sequence[int], sizes=(3,)) -> list[int]:
    """A form's entries (row-major) at the internal tangent ``tangent`` (φ, then ρ), as
    ``fused.entries``/``se3.closed_form``: θ = ‖φ‖, the form's coefficients at θ, its program."""
    from reference.precise import fused
    from reference.precise.formeval import coefficient_names

    theta = tape.norm(tangent[:3])
    values = tape.coefficients(coefficient_names(form), theta)
    used = tangent[:6] if fused.uses_rho(form) else tangent[:3]
    return tape.program(fused.program(form, sizes), [*used, *values])


def _form_kernel(name: str, form, sizes=(3,), order: Sequence[int] | None = None) -> Kernel:
    """A form of φ alone: ``order`` permutes the outputs (a convention's layout)."""
    tape = Tape(3)
    outs = _form(tape, form, [0, 1, 2], sizes)
    if order is not None:
        outs = [outs[k] for k in order]
    return Kernel(name, tape, outs)


@cache
def _so3(op: str) -> Kernel:
    from reference.symbolic import so3 as sym

    return _form_kernel(f"SO3.{op}", sym.FORMS[op])


@cache
def _s3_exp(order: str) -> Kernel:
    from reference.symbolic import s3 as sym

    perm = None if order == "wxyz" else [1, 2, 3, 0]  # layout.quat_out
    return _form_kernel("S3.exp", sym.FORMS["exp"], (1, 3), perm)


@cache
def _se3(op: str, tangent_order: str, rotation_form: str, quaternion_order: str) -> Kernel:
    """SE(3) as ``reference.precise.se3``: exp = [Exp(φ), V(φ)ρ] (the rotation by SO(3)'s
    form, or S³'s in the quaternion form), V and V⁻¹ flat, the Jacobians' 6×6 blocks in the
    convention's tangent order (``layout.jacobian_out``)."""
    from reference.precise.layout import tangent_perm
    from reference.symbolic import s3 as s3sym
    from reference.symbolic import se3 as sym
    from reference.symbolic import so3 as so3sym
    from reference.symbolic.forms import BlockForm

    conv = Convention(tangent_order=tangent_order, rotation_form=rotation_form,
                      quaternion_order=quaternion_order)
    tape = Tape(6)
    tau = _internal_slots("SE3", conv, 6)
    if op == "exp":
        v = _form(tape, sym.FORMS["V"], tau)
        t = [tape._chain("add", [_product(tape, v[3 * i + j], tau[3 + j]) for j in range(3)],
                         0) for i in range(3)]
        if rotation_form == "quaternion":
            q = _form(tape, s3sym.FORMS["exp"], tau, (1, 3))
            if quaternion_order != "wxyz":
                q = [q[1], q[2], q[3], q[0]]
            return Kernel("SE3.exp", tape, [*q, *t])
        r = _form(tape, so3sym.FORMS["exp"], tau)
        zero, one = tape.constant(0, 1, 0), tape.constant(1, 1, 0)
        rows = [[*r[3 * i:3 * i + 3], t[i]] for i in range(3)] + [[zero, zero, zero, one]]
        return Kernel("SE3.exp", tape, [x for row in rows for x in row])
    form = sym.FORMS[op]
    sizes = sym.TANGENT_BLOCKS if isinstance(form, BlockForm) else (3,)
    outs = _form(tape, form, tau, sizes)
    perm = tangent_perm("SE3", conv)
    if op not in ("V", "V_inv") and perm is not None:
        outs = [outs[perm[i] * 6 + perm[j]] for i in range(6) for j in range(6)]
    return Kernel(f"SE3.{op}", tape, outs)


def _product(tape: Tape, a: int, b: int) -> int:
    out = tape.new()
    tape.emit("mul", out, a, b)
    return out


COVERED = ({("SO3", op) for op in ("exp", "jl", "jr", "jl_inv", "jr_inv")} | {("S3", "exp")}
           | {("SE3", op) for op in ("exp", "jl", "jr", "jl_inv", "jr_inv", "V", "V_inv")})
"""The ops whose Arb path is exactly a tape (``reference.precise.so3._form_op``,
``s3.exp``, ``se3.exp`` and ``se3._form_op``): the rest run on the Python path."""


def kernel(group: str, op: str, convention: Convention) -> Kernel | None:
    """The op's kernel where the tape covers it and the module is available, else None."""
    if (group, op) not in COVERED or not available():
        return None
    if group == "S3":
        return _s3_exp(convention.quaternion_order)
    if group == "SE3":
        return _se3(op, convention.tangent_order, convention.rotation_form,
                    convention.quaternion_order)
    return _so3(op)
