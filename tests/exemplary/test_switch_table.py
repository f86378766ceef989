"""The committed switch table: it loads, its series are the exact Taylor coefficients, and its
claimed max errors are reproduced by a fresh measurement on a grid it was not measured on. The
table holds the θ coefficients (series in θ²) and Sim(3)'s functions of λ (series in λ, switch
on |λ|)."""

from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest

from verify.commands import advise
from verify.exemplary import coefficients, switches

pytestmark = pytest.mark.dispatch  # make test runs these again under each lower dispatch level

RULES = coefficients.rules()
KEYS = sorted(k for k in RULES if k[0] in switches.ORDER)
LAMBDA_KEYS = sorted(k for k in RULES if k[0] in switches.LAMBDA_ORDER)


def test_table_covers_every_coefficient_and_dtype():
    names = switches.ORDER + switches.LAMBDA_ORDER
    assert set(RULES) == {(n, d) for n in names for d in switches.DTYPES}
    for rule in RULES.values():
        assert rule.switch > 0 and 1 <= rule.order <= len(rule.series)


@pytest.mark.parametrize("name,dtype", KEYS)
def test_series_are_the_exact_taylor_coefficients(name, dtype):
    rule = RULES[(name, dtype)]
    assert rule.series[: rule.order] == switches.series(name)[: rule.order]


def fresh_grid(name: str, dtype: str, switch: float) -> np.ndarray:
    # 7 points per decade, offset from the measurement grid, plus a band around the switch
    top = coefficients.DOMAIN[name]
    coarse = np.geomspace(1.3e-12, top * 0.999, 95)
    band = np.geomspace(switch * 0.8, min(switch * 1.25, top), 41)
    return np.unique(np.concatenate([coarse, band]).astype(dtype))


def max_error(name: str, dtype: str, theta: np.ndarray) -> float:
    hi, lo = switches.exact(name, theta)
    got = coefficients.evaluate(name, theta)
    return float(np.max(np.abs((got.astype(np.float64) - hi) - lo) / np.abs(hi)
                        / switches.EPS[dtype]))


@pytest.mark.parametrize("name,dtype", KEYS)
def test_claimed_max_error_is_reproduced(name, dtype):
    rule = RULES[(name, dtype)]
    # every 4th point of the measurement grid: at most the claim, which is a max over a superset
    sub = switches.grid(name, dtype)[::4]
    assert max_error(name, dtype, sub) <= rule.max_error * (1 + 1e-12)
    # a grid offset from it: rounding errors fall differently, so allow 0.25 eps of sampling
    fresh = max_error(name, dtype, fresh_grid(name, dtype, rule.switch))
    assert fresh <= rule.max_error + 0.25, (name, dtype, fresh, rule.max_error)
    assert rule.max_error <= 2.5


def test_value_at_zero_is_the_constant_term():
    for name, dtype in KEYS:
        zero = np.zeros(3, dtype)
        assert np.array_equal(coefficients.evaluate(name, zero),
                              np.full(3, float(RULES[(name, dtype)].series[0]), dtype))
    for name, dtype in LAMBDA_KEYS:
        zero = np.zeros(3, dtype)
        assert np.array_equal(coefficients.evaluate_lambda(name, zero),
                              np.full(3, float(RULES[(name, dtype)].series[0]), dtype))


@pytest.mark.parametrize("name,dtype", LAMBDA_KEYS)
def test_lambda_series_are_the_exact_taylor_coefficients(name, dtype):
    rule = RULES[(name, dtype)]
    assert rule.series[: rule.order] == switches.lambda_series(name)[: rule.order]


def fresh_lambda_grid(switch: float, dtype: str) -> np.ndarray:
    # 7 magnitudes per decade offset from the measurement grid, a band around the switch, both
    # signs
    top = coefficients.LAMBDA_DOMAIN
    mag = np.concatenate([np.geomspace(1.3e-12, top * 0.999, 95),
                          np.geomspace(switch * 0.8, min(switch * 1.25, top), 41)])
    return np.unique(np.concatenate([mag, -mag]).astype(dtype))


def max_lambda_error(name: str, dtype: str, lam: np.ndarray) -> float:
    hi, lo = switches.lambda_exact(name, lam)
    got = coefficients.evaluate_lambda(name, lam)
    return float(np.max(np.abs((got.astype(np.float64) - hi) - lo) / np.abs(hi)
                        / switches.EPS[dtype]))


@pytest.mark.parametrize("name,dtype", LAMBDA_KEYS)
def test_claimed_lambda_max_error_is_reproduced(name, dtype):
    rule = RULES[(name, dtype)]
    sub = switches.lambda_grid(dtype)[::4]
    assert max_lambda_error(name, dtype, sub) <= rule.max_error * (1 + 1e-12)
    fresh = max_lambda_error(name, dtype, fresh_lambda_grid(rule.switch, dtype))
    assert fresh <= rule.max_error + 0.25, (name, dtype, fresh, rule.max_error)
    assert rule.max_error <= 2.5


def test_measurement_picks_a_series_where_the_closed_form_cancels():
    """C = (θ − sin θ)/θ³ loses all digits for small θ: the chosen switch must cover that, and a
    remeasurement of one rule agrees with the table."""
    rule = switches.measure("C", "float32")
    table = RULES[("C", "float32")]
    assert rule.form == table.form and rule.order == table.order
    assert rule.switch == pytest.approx(table.switch, rel=0.3)
    assert abs(rule.max_error - table.max_error) < 0.1
    assert rule.switch > 1e-2


def test_advise_prints_the_table(capsys):
    parser = __import__("argparse").ArgumentParser()
    advise.add_arguments(parser)
    assert advise.run(parser.parse_args(["--json", "--dtype", "float32"])) == 0
    rows = json.loads(capsys.readouterr().out)["rules"]
    assert {r["function"] for r in rows} == set(switches.ORDER) | set(switches.LAMBDA_ORDER)
    assert all(r["dtype"] == "float32" for r in rows)
    assert advise.run(parser.parse_args([])) == 0
    assert "switch θ" in capsys.readouterr().out


def test_advise_write_needs_remeasure():
    from verify.errors import UserError

    parser = __import__("argparse").ArgumentParser()
    advise.add_arguments(parser)
    with pytest.raises(UserError, match="--remeasure"):
        advise.run(parser.parse_args(["--write"]))


def test_rule_round_trips_through_json():
    rule = RULES[("D", "float64")]
    data = json.loads(json.dumps(rule.to_dict()))
    assert [Fraction(s) for s in data["series"]] == list(rule.series)
