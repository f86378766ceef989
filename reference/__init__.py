"""lieverify.reference: the truth every error is measured against.

``reference.symbolic`` derives formulas and exact series with sympy; ``reference.precise``
evaluates every operation at any precision (Arb balls through python-flint, and mpmath).
``reference.ops`` and ``reference.conventions`` are the shared contract: which operations
exist, what their inputs and outputs are, and how a library lays them out.

This package never imports ``verify``.
"""

__version__ = "0.2.0"
