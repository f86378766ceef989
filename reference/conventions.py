"""Conventions are data: how a library lays out tangents, quaternions and elements.

The reference computes directly in the requested convention; adapters only permute or negate
entries, never do float arithmetic on outputs.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace

TANGENT_ORDERS = ("phi_rho", "rho_phi")
"""``phi_rho``: rotation part first (the note's: SE(3) [φ, ρ], SE(2) [θ, ρx, ρy],
Sim(3) [φ, ρ, λ]); ``rho_phi``: translation first (SE(3) [ρ, φ], SE(2) [ρx, ρy, θ],
Sim(3) [ρ, φ, λ]). Sim(3)'s λ is last in both."""

QUATERNION_ORDERS = ("wxyz", "xyzw")

SIM3_MATRICES = ("R_t_sinv", "sR_t_1")
"""``R_t_sinv``: [R t; 0 s⁻¹] (the note's, algebra [φ^ ρ; 0 −λ]); ``sR_t_1``: [sR t; 0 1]
(algebra [φ^ + λI ρ; 0 0]). In both, s = exp(λ)."""

ROTATION_FORMS = ("matrix", "quaternion")
"""How SE(3) and Sim(3) elements are stored: ``matrix`` is the full 4×4 homogeneous matrix,
row-major (16 numbers); ``quaternion`` is [q (4, in quaternion_order), t (3)] for SE(3) and
[q, t, s] for Sim(3). SO(3) elements are always 3×3 matrices and S³ elements quaternions."""


EULER_RANGES = ("principal", "first_in_0_pi")
"""The canonical ranges of a to_euler output (``reference.euler.RANGES``)."""

EULER_LOCKS = ("third_zero", "first_zero", "any")
"""What a to_euler output is exactly at the lock (``reference.euler.LOCK_CHOICES``)."""

OPTIONAL = {"euler_range": "principal", "euler_lock": "third_zero"}
"""Fields that only Euler-angle outputs read: left out of ``key()`` and ``to_dict()`` at their
defaults, so that every other op's cache key and every convention object written before
them are unchanged."""


class ConventionError(ValueError):
    """A convention field holds a value that is not one of its allowed values."""


@dataclass(frozen=True)
class Convention:
    tangent_order: str = "phi_rho"
    quaternion_order: str = "wxyz"
    sim3_matrix: str = "R_t_sinv"
    rotation_form: str = "matrix"
    euler_range: str = "principal"
    euler_lock: str = "third_zero"

    def __post_init__(self) -> None:
        allowed = {
            "tangent_order": TANGENT_ORDERS,
            "quaternion_order": QUATERNION_ORDERS,
            "sim3_matrix": SIM3_MATRICES,
            "rotation_form": ROTATION_FORMS,
            "euler_range": EULER_RANGES,
            "euler_lock": EULER_LOCKS,
        }
        for name, values in allowed.items():
            value = getattr(self, name)
            if value not in values:
                raise ConventionError(
                    f"convention field {name!r} = {value!r}; expected one of {', '.join(values)}"
                )

    def key(self) -> str:
        """A stable string for cache keys and file names."""
        return ",".join(f"{k}={v}" for k, v in self.to_dict().items())

    def to_dict(self) -> dict[str, str]:
        return {k: v for k, v in asdict(self).items() if OPTIONAL.get(k) != v}

    @classmethod
    def from_dict(cls, data: dict[str, str]) -> Convention:
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConventionError(
                f"unknown convention field(s) {', '.join(unknown)}; "
                f"known: {', '.join(sorted(known))}"
            )
        return cls(**data)

    @classmethod
    def parse(cls, text: str) -> Convention:
        """Parse ``"tangent_order=rho_phi,quaternion_order=xyzw"`` (empty string: the default)."""
        data: dict[str, str] = {}
        for part in filter(None, (p.strip() for p in text.split(","))):
            if "=" not in part:
                raise ConventionError(f"convention item {part!r} is not of the form field=value")
            name, value = (s.strip() for s in part.split("=", 1))
            data[name] = value
        return cls.from_dict(data)

    def with_(self, **changes: str) -> Convention:
        return replace(self, **changes)


NOTE = Convention()
"""The seed note's conventions: [φ, ρ] (λ last), wxyz, [R t; 0 s⁻¹], matrices."""
