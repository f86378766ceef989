"""The exemplary target follows the Target protocol and is reachable by name."""

from __future__ import annotations

import numpy as np
from exemplary_cases import errors, rounded
from hypothesis import given, settings
from hypothesis import strategies as st

from reference import ops
from reference.conventions import NOTE
from verify.exemplary import target
from verify.targets.base import TargetInfo, check_output


def test_metadata():
    info = target.info()
    assert info.name == "exemplary" and info.convention == NOTE
    assert info.dtypes == ("float64", "float32")
    # every op of these groups in the catalogue, and nothing that is not implemented
    groups = ("SO2", "SE2", "SO3", "S3", "SE3", "Sim3")
    wanted = {(g, o.name) for g in groups for o in ops.ops_of(g)}
    assert set(info.ops) == wanted
    assert TargetInfo.from_dict(info.to_dict()) == info


def test_outputs_have_the_catalogue_shape_and_dtype():
    rng = np.random.default_rng(3)
    for (group, op), sig in target.info().ops.items():
        for dtype in target.dtypes:
            inputs = [rng.normal(size=(5, k)).astype(dtype) for k in sig.inputs]
            for k, kind in enumerate(ops.op(group, op).inputs):
                if kind != "element":
                    continue
                tangent = rng.normal(size=(5, ops.GROUPS[group].dof)).astype(dtype)
                exp = target if target.offers(group, "exp") else None
                inputs[k] = (exp.run(group, "exp", [tangent], dtype) if exp else
                             rounded(group, "exp", [tangent], dtype))
            if ops.op(group, op).inputs == ("quaternion",):
                inputs[0] = target.run("S3", "exp", [inputs[0][:, :3]], dtype)
            out = target.run(group, op, inputs, dtype)
            assert check_output(out, 5, sig.output, dtype) is None
            assert out.dtype == np.dtype(dtype), (group, op, dtype)
            assert np.isfinite(out).all()


directions = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: sum(x * x for x in v) > 1e-2)


@settings(max_examples=40)
@given(u=directions, log_theta=st.floats(-12, np.log10(np.pi)), dtype=st.sampled_from(
    ["float64", "float32"]))
def test_so3_exp_log_any_angle(u, log_theta, dtype):
    """Exp and Log of SO(3) at an arbitrary angle and axis, against the reference."""
    u = np.asarray(u) / np.linalg.norm(u)
    phi = (10.0**log_theta * u)[None, :].astype(dtype)
    r = target.run("SO3", "exp", [phi], dtype)
    assert np.nanmax(errors("SO3", "exp", r, [phi], dtype)) <= 2.5
    assert np.nanmax(errors("SO3", "log", target.run("SO3", "log", [r], dtype), [r],
                            dtype)) <= 2.0


def test_resolvable_by_name():
    from verify.targets.resolve import resolve_target

    assert resolve_target("exemplary") is target
