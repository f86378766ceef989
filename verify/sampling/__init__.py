"""Sampling: the inputs the whole harness runs on, per regime, seeded and deterministic.

``sample(Case(group, op, dtype, convention), n, seed)`` gives a ``SampleSet``; regimes are named
data in ``verify.sampling.regimes``.
"""

from verify.sampling.inputs import (
    SAMPLER_VERSION,
    assemble,
    default_count,
    draw_tangents,
    from_inputs,
    rotation_part,
    sample,
    sources,
)
from verify.sampling.regimes import (
    ANGLE_REGIMES,
    LAMBDA_REGIMES,
    REGIMES,
    TRANSLATION_REGIMES,
    Regime,
    classify,
    regime,
)
from verify.sampling.sampleset import DTYPES, Case, SampleSet

__all__ = [
    "ANGLE_REGIMES",
    "DTYPES",
    "LAMBDA_REGIMES",
    "REGIMES",
    "SAMPLER_VERSION",
    "TRANSLATION_REGIMES",
    "Case",
    "Regime",
    "SampleSet",
    "assemble",
    "classify",
    "default_count",
    "draw_tangents",
    "from_inputs",
    "regime",
    "rotation_part",
    "sample",
    "sources",
]
