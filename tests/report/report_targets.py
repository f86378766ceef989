"""Targets with known defects at known inputs, for the report's tests.

``picky``: SO3.exp is ``careful``'s but aborts the process when a batch holds θ = 0 exactly;
SO3.log is ``careful``'s but raises when a batch holds a rotation whose trace is below −0.9
(θ near π). S3.log returns the non-principal vector φ + 2π φ/‖φ‖ wherever ‖φ‖ > 1.
"""

import os
from pathlib import Path

import numpy as np

from verify.targets import Target
from verify.targets.specimens import careful

_exp = careful.careful.ops[("SO3", "exp")]
_log = careful.careful.ops[("SO3", "log")]
_s3_log = careful.careful.ops[("S3", "log")]

picky = Target("picky", "0.1", dtypes=("float64",))


@picky.op("SO3", "exp")
def _picky_exp(phi):
    if np.any(np.all(phi == 0, axis=1)):
        os.abort()
    return _exp(phi)


@picky.op("SO3", "log")
def _picky_log(m):
    r = m.reshape(-1, 3, 3)
    if np.any(r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2] < -0.9):
        raise ValueError("picky refuses rotations near pi")
    return _log(m)


@picky.op("S3", "log")
def _other_branch(q):
    phi = _s3_log(q)
    theta = np.sqrt(np.sum(phi * phi, axis=1))
    far = theta > 1
    phi[far] += (2 * np.pi / theta[far])[:, None] * phi[far]
    return phi


HERE = Path(__file__).resolve().parent
PICKY = f"{HERE / 'report_targets.py'}:picky"
MISSING = f"{HERE / 'no_such_file.py'}:target"
TARGETS = ["exemplary", "bad-no-zero-guard", "bad-log-acos", PICKY, MISSING]


def finding(record, target, case, regime, cls):
    """The finding of ``record`` for this cell and class, or None."""
    hits = [f for f in record["findings"] if f["target"] == target and f["case"] == case
            and f["regime"] == regime and f["class"] == cls]
    return hits[0] if hits else None
