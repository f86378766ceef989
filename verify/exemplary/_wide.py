"""The operations of the exemplary whose float32 results would depend on the CPU, widened.

numpy dispatches its float32 loops for sin, cos, arctan2, exp, expm1, log, tanh, … to
different SIMD code by CPU (AVX-512, AVX2 or the x86-64-v2 baseline), and those differ by a few
ulps; matrix products go to OpenBLAS, whose kernel (chosen by CPU as well) decides the order of
the sums and whether they are fused (FMA). Where a float32 form cancels (φ₃(−λ), the words of
the Jacobians' Q block beyond π) those ulps became eps of the result, and a bound measured on
one machine did not hold on another.

Here a float32 operand is widened to float64, the float64 operation applied and the result
rounded once to float32. float64 loops differ between CPUs by about an ulp of float64, 2⁻²⁹ of
an ulp of float32 (and the products of float32 values are exact in float64, fused or not),
which the rounding removes except where a value falls within that of a float32 rounding tie:
the float32 result is the correctly rounded value (to those odds, for the products: of the
exact sum of products), the same on every CPU, and is float32.

float64 operands go to numpy unchanged: the float64 paths are as before, and still round as
the CPU's float64 loops and BLAS kernel do. Everything else the exemplary computes is
elementwise + − × ÷ and √, which IEEE 754 rounds correctly on every CPU.
"""

from __future__ import annotations

import numpy as np

_FLOAT32 = np.dtype(np.float32)


def once(f, *args: np.ndarray) -> np.ndarray:
    """f(*args); where the arguments are float32, f evaluated on them widened to float64 and
    its result rounded once to float32."""
    dtype = np.result_type(*args)
    if dtype != _FLOAT32:
        return f(*args)
    # past float32's range the rounding gives ±inf, and warns (as "overflow in cast") under the
    # caller's np.errstate as the float32 loop would
    return f(*(np.asarray(a, np.float64) for a in args)).astype(dtype)


def _widened(f: np.ufunc):
    def g(*args: np.ndarray) -> np.ndarray:
        return once(f, *args)

    g.__name__ = g.__qualname__ = f.__name__
    g.__doc__ = f"numpy.{f.__name__} by ``once``"
    return g


sin = _widened(np.sin)
cos = _widened(np.cos)
tanh = _widened(np.tanh)
arctan2 = _widened(np.arctan2)
exp = _widened(np.exp)
expm1 = _widened(np.expm1)
log = _widened(np.log)
hypot = _widened(np.hypot)
matmul = _widened(np.matmul)
