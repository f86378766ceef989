"""An exemplary float implementation of the catalogue's operations, in batched numpy.

One module per group (``so2``, ``se2``, ``so3``, ``s3``, ``se3``, ``sim3``), each op a
function of (n, size) arrays in the note's convention that computes in the dtype of its
input (what the CPU would round differently in float32, the elementary functions, matrix
products and the Jacobians' Q blocks, is evaluated in float64 and rounded once: ``_wide``);
scalar coefficients come from ``coefficients`` with switch points and series orders measured
by ``switches`` and stored in ``switch_table.json`` (``lieverify advise`` prints it).
``target`` exposes it all as the ``Target`` named "exemplary".
"""

from __future__ import annotations

from verify.exemplary.target import target

__all__ = ["target"]
