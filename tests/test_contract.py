"""The shared contract: groups, operations, sizes and conventions."""

import pytest

from reference import ops
from reference.conventions import NOTE, Convention, ConventionError


def test_every_group_has_the_common_operations():
    for g in ops.GROUPS:
        names = {o.name for o in ops.ops_of(g)}
        assert {"exp", "log", "jl", "jr", "jl_inv", "jr_inv", "adjoint", "compose",
                "inverse", "act"} <= names


@pytest.mark.parametrize(
    "group, kind, conv, n",
    [
        ("SO2", "element", NOTE, 4),
        ("SE2", "tangent", NOTE, 3),
        ("SO3", "element", NOTE, 9),
        ("SE3", "element", NOTE, 16),
        ("SE3", "element", Convention(rotation_form="quaternion"), 7),
        ("Sim3", "element", Convention(rotation_form="quaternion"), 8),
        ("Sim3", "jacobian", NOTE, 49),
        ("S3", "element", NOTE, 4),
        ("SE3", "block", NOTE, 9),
    ],
)
def test_sizes(group, kind, conv, n):
    assert ops.size(group, kind, conv) == n


def test_unknown_names_are_named_in_the_error():
    with pytest.raises(ops.UnknownOpError, match="'SO4'"):
        ops.op("SO4", "exp")
    with pytest.raises(ops.UnknownOpError, match="'expp'.*known: exp"):
        ops.op("SO3", "expp")


def test_convention_round_trip_and_validation():
    c = Convention.parse("tangent_order=rho_phi, quaternion_order=xyzw")
    assert c.tangent_order == "rho_phi" and c.quaternion_order == "xyzw"
    assert Convention.parse(c.key()) == c
    assert Convention.parse("") == NOTE
    with pytest.raises(ConventionError, match="tangent_order.*'phi_first'"):
        Convention.parse("tangent_order=phi_first")
    with pytest.raises(ConventionError, match="unknown convention field"):
        Convention.parse("order=wxyz")
    with pytest.raises(ConventionError, match="not of the form"):
        Convention.parse("wxyz")
