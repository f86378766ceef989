"""⊕, ⊖ and interpolation (``reference.ops``) from a group module's own exp, log, compose and
inverse: rplus X·Exp(τ), lplus Exp(τ)·X, rminus Log(X⁻¹Y), lminus Log(Y X⁻¹), interpolate
X·Exp(t·Log(X⁻¹Y)).

Nothing else is needed for them to be as accurate as the problem allows: ⊖ of nearby elements
is ill-conditioned (X⁻¹Y is the identity plus the difference, so each input's rounding moves
the result by an ulp of X, which is the condition number's 1/‖Y ⊖ X‖), and the product
rounds X⁻¹Y to about that ulp; what the Log adds is its own error on a small angle. A float32
input is computed in float64 and rounded once (``_wide.once``), as the Log Jacobians are.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from verify.exemplary import _wide as wide


def ops(module) -> dict[str, Callable[..., np.ndarray]]:
    """The manifold operations of the group whose exemplary module is ``module``."""
    exp, log, compose, inverse = module.exp, module.log, module.compose, module.inverse

    def rplus(x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return wide.once(lambda a, b: compose(a, exp(b)), x, tau)

    def lplus(x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return wide.once(lambda a, b: compose(exp(b), a), x, tau)

    def rminus(y: np.ndarray, x: np.ndarray) -> np.ndarray:
        return wide.once(lambda a, b: log(compose(inverse(b), a)), y, x)

    def lminus(y: np.ndarray, x: np.ndarray) -> np.ndarray:
        return wide.once(lambda a, b: log(compose(a, inverse(b))), y, x)

    def interpolate(x: np.ndarray, y: np.ndarray, t: np.ndarray) -> np.ndarray:
        return wide.once(lambda a, b, c: compose(a, exp(c * log(compose(inverse(a), b)))),
                         x, y, t)

    return {"rplus": rplus, "lplus": lplus, "rminus": rminus, "lminus": lminus,
            "interpolate": interpolate}
