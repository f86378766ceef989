"""The operation catalogue as a user reads it: ``lieverify ops [GROUP] [--convention K=V,…]``.

``listing(group, convention)`` is every operation of ``reference.ops`` with its definition, its
inputs' and output's kinds and sizes in ``convention`` (``reference.ops.input_sizes``,
``output_size``) and the convention fields that apply to it (``fields_for``); ``render`` is the
text, ``dumps`` the strict JSON (schema: ``verify/schemas/ops.schema.json``). ``METRICS`` is the
one definition of normwise, componentwise, κ and excess: ``lieverify ops --help`` prints it and
the README's "Error metrics" section is the same text (a test holds them equal).
"""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path

from reference import conventions as cv
from reference import ops as catalogue
from reference.conventions import NOTE, Convention

FORMAT = "lieverify-ops"
VERSION = 1
SCHEMA = Path(__file__).resolve().parent / "schemas" / "ops.schema.json"

KINDS = {
    "tangent": "the group's tangent vector: dof numbers, in the convention's tangent_order",
    "element": "a group element: the row-major matrix, or for SE3/Sim3 with rotation_form = "
               "quaternion [q, t] / [q, t, s]; for S3 the unit quaternion",
    "point": "a point of the space the group acts on (2 or 3 numbers)",
    "quaternion": "a unit quaternion (4 numbers, in the convention's quaternion_order)",
    "jacobian": "a dof×dof matrix, row-major (Jacobians and the adjoint), rows and columns in "
                "the tangent_order",
    "block": "a 3×3 matrix, row-major (V and V⁻¹ of SE3 and Sim3)",
    "scalar": "one real number: the parameter t of interpolate and slerp (0 gives the first "
              "element, 1 the second; outside [0, 1] extrapolates)",
    "axis": "a rotation axis u (3 numbers; the reference normalises it exactly)",
    "angle": "a rotation angle θ in radians (one number, any sign and size)",
    "axis_angle": "[u, θ]: the unit axis and the angle of the principal Log, θ ∈ [0, π] (4 "
                  "numbers); at θ = 0 any unit axis is right, at θ = π both ±u",
    "euler": "Euler angles (α, β, γ) of the op's axis sequence ijk, R = R_i(α) R_j(β) R_k(γ) "
             "(intrinsic; an extrinsic sequence is the reversed name with the angles reversed); "
             "canonical ranges α, γ ∈ [−π, π], β ∈ [−π/2, π/2] (Tait–Bryan) or [0, π] (proper)",
}
"""What each kind of value is (the layouts of ``reference.ops``)."""

FIELDS = {
    "tangent_order": "phi_rho: rotation part first (SE2 [θ, ρx, ρy], SE3 [φ, ρ], Sim3 [φ, ρ, λ]); "
                     "rho_phi: translation first (SE2 [ρx, ρy, θ], SE3 [ρ, φ], Sim3 [ρ, φ, λ]); "
                     "Sim3's λ last in both",
    "quaternion_order": "wxyz or xyzw: where the scalar part of a quaternion is",
    "sim3_matrix": "R_t_sinv: [R t; 0 s⁻¹], algebra [φ^ ρ; 0 −λ]; sR_t_1: [sR t; 0 1], algebra "
                   "[φ^ + λI ρ; 0 0]; s = exp(λ)",
    "rotation_form": "how SE3 and Sim3 elements are stored: matrix (the 4×4 homogeneous matrix, "
                     "16 numbers) or quaternion ([q, t], 7; Sim3 [q, t, s], 8)",
    "euler_range": "the canonical ranges of a to_euler output: principal (α, γ ∈ [−π, π], β ∈ "
                   "[−π/2, π/2] Tait–Bryan or [0, π] proper) or first_in_0_pi (α ∈ [0, π], "
                   "β, γ ∈ [−π, π], Eigen's eulerAngles)",
    "euler_lock": "what a to_euler output is exactly at the lock, where only α ± γ is "
                  "determined: third_zero (γ = 0), first_zero (α = 0) or any",
}
"""What each field of ``reference.conventions.Convention`` lays out."""

VALUES = {"tangent_order": cv.TANGENT_ORDERS, "quaternion_order": cv.QUATERNION_ORDERS,
          "sim3_matrix": cv.SIM3_MATRICES, "rotation_form": cv.ROTATION_FORMS,
          "euler_range": cv.EULER_RANGES, "euler_lock": cv.EULER_LOCKS}

METRICS = """\
Every error is measured against the reference's certified value (exact to 2⁻⁸⁰ relative, or
correctly rounded), never against a rounded one, in eps of the case's dtype (2⁻⁵² for float64,
2⁻²³ for float32), and fractional (0.37 eps is meaningful):

- normwise: ‖got − exact‖₂ / ‖exact‖₂ / eps over the whole output. Where the exact output is
  the zero vector, the absolute error ‖got‖₂ / eps; where its norm is below the dtype's smallest
  normal, relative to that smallest normal. Bounds, the gate and the report's cells use it
  unless they say otherwise.
- componentwise: max over the output's components of |got_i − exact_i| / ulp(exact_i), in
  ulps, each component's ulp floored at ulp(eps · max_j |exact_j|): small entries are judged
  relative to themselves, an exactly zero entry on that floor (not at the subnormal spacing).
- κ: the mixed condition number of the operation at the input: the relative change of the
  output (normwise) when every input component moves by its own relative amount
  (componentwise), at first order, in the worst direction — max over signs s of
  ‖Σ_j s_j x_j ∂f/∂x_j‖ / ‖f‖ — so κ·eps is the largest error that rounding each input
  component to the dtype forces. The reference computes it from the exact operation's
  derivative at the float input (Arb, steps of 2⁻⁸⁰, one-sided).
- excess: normwise / max(κ, 1): the error the implementation adds beyond what the problem's
  conditioning forces (where κ is not computed, excess = normwise, an upper bound). Where
  κ·eps ≥ 1 the input's rounding alone can change every digit of the output (an input an ulp
  or so from a pole, as J⁻¹ and V⁻¹ at θ = 2π): excess is not defined there, and a finite
  output is no wrong answer (NaN and inf still are).
"""
"""The one definition of the error metrics (``verify.metrics`` computes them)."""


def parse_convention(text: str | None) -> Convention:
    """``"tangent_order=rho_phi,quaternion_order=xyzw"`` (None or empty: the note's)."""
    return Convention.parse(text) if text else NOTE


def fields_for(group: str, op: str, convention: Convention = NOTE) -> list[str]:
    """The convention fields that change the layout or the meaning of ``group.op``'s inputs or
    output under ``convention`` (the others can take any value: the op reads the same floats
    the same way). tangent_order: a tangent or Jacobian of a group with a rotation and a
    translation part (SE2, SE3, Sim3); quaternion_order: a quaternion, an S3 element, or an
    SE3/Sim3 element in quaternion form; rotation_form: an SE3/Sim3 element; sim3_matrix: a Sim3
    element or V block (the Jacobians are the same in both: the two algebras have one ad).
    ``tests/verify/test_ops_catalogue.py`` checks this against the reference wherever the
    inputs read the same under every convention."""
    o = catalogue.op(group, op)
    kinds = {*o.inputs, o.output}
    found = []
    if group in ("SE2", "SE3", "Sim3") and kinds & {"tangent", "jacobian"}:
        found.append("tangent_order")
    if "quaternion" in kinds or (group == "S3" and "element" in kinds) or (
            group in ("SE3", "Sim3") and "element" in kinds
            and convention.rotation_form == "quaternion"):
        found.append("quaternion_order")
    if group == "Sim3" and kinds & {"element", "block"}:
        found.append("sim3_matrix")
    if group in ("SE3", "Sim3") and "element" in kinds:
        found.append("rotation_form")
    if o.output == "euler":
        found += ["euler_range", "euler_lock"]
    order = [f.name for f in fields(Convention)]
    return sorted(found, key=order.index)


def listing(group: str | None = None, convention: Convention = NOTE) -> dict:
    """Every operation (of ``group``, or of every group) under ``convention``, as plain data."""
    groups = [catalogue.group(group)] if group else list(catalogue.GROUPS.values())
    conv = {f.name: getattr(convention, f.name) for f in fields(Convention)}  # every field
    ops = []
    for g in groups:
        for o in catalogue.ops_of(g.name):
            sizes = catalogue.input_sizes(g.name, o.name, convention)
            ops.append({
                "group": g.name, "op": o.name, "definition": o.definition,
                "inputs": [{"kind": k, "size": s} for k, s in zip(o.inputs, sizes)],
                "output": {"kind": o.output,
                           "size": catalogue.output_size(g.name, o.name, convention)},
                "convention_fields": {f: getattr(convention, f)
                                      for f in fields_for(g.name, o.name, convention)},
            })
    return {
        "format": FORMAT, "version": VERSION, "convention": conv,
        "groups": [{"name": g.name, "dof": g.dof, "space_dim": g.space_dim,
                    "matrix_dim": g.matrix_dim, "description": g.description}
                   for g in groups],
        "kinds": dict(KINDS),
        "fields": {name: {"values": list(VALUES[name]), "default": getattr(NOTE, name),
                          "meaning": FIELDS[name]} for name in conv},
        "ops": ops,
    }


def dumps(data: dict) -> str:
    """Strict JSON (no NaN or infinity)."""
    return json.dumps(data, indent=1, ensure_ascii=False, allow_nan=False)


def render(data: dict) -> str:
    """The listing as text: per group, one line per operation."""
    conv = ",".join(f"{k}={v}" for k, v in data["convention"].items())
    lines = [f"Operations of the catalogue (reference/ops.py), convention {conv}.",
             "Sizes are numbers of floats per point (flat, matrices row-major); 'fields' are "
             "the convention fields that apply to the operation.", ""]
    by_group: dict[str, list[dict]] = {}
    for o in data["ops"]:
        by_group.setdefault(o["group"], []).append(o)
    for g in data["groups"]:
        lines.append(f"{g['name']}: {g['description']} (dof {g['dof']})")
        rows = []
        for o in by_group.get(g["name"], []):
            ins = ", ".join(f"{i['kind']}[{i['size']}]" for i in o["inputs"])
            rows.append((o["op"], f"{ins} → {o['output']['kind']}[{o['output']['size']}]",
                         ", ".join(o["convention_fields"]) or "–", o["definition"]))
        widths = [max(len(r[i]) for r in rows) for i in range(3)]
        header = ("op", "inputs → output", "fields")
        widths = [max(w, len(h)) for w, h in zip(widths, header)]
        lines.append("  " + "  ".join(h.ljust(w) for h, w in zip(header, widths))
                     + "  definition")
        for r in rows:
            lines.append("  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)) + "  " + r[3])
        lines.append("")
    lines.append("Kinds:")
    lines += [f"  {k}: {v}" for k, v in data["kinds"].items()]
    lines.append("Convention fields (--convention K=V,...):")
    lines += [f"  {k} ({' | '.join(v['values'])}; now {data['convention'][k]}): {v['meaning']}"
              for k, v in data["fields"].items()]
    return "\n".join(lines) + "\n"
