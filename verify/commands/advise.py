"""``lieverify advise [--dtype D] [--json] [--remeasure [--write]]``: the measured switch table."""

from __future__ import annotations

import argparse
import json
from typing import TYPE_CHECKING

from verify.errors import UserError

if TYPE_CHECKING:
    from verify.exemplary import coefficients

DTYPES = ("float64", "float32")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--dtype", choices=DTYPES, action="append",
                        help="only this dtype (repeatable; default both)")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    parser.add_argument("--remeasure", action="store_true",
                        help="measure the table again against mpmath instead of reading it")
    parser.add_argument("--write", action="store_true",
                        help="with --remeasure: replace the committed table (atomically)")


def table_rows(rules: dict[tuple[str, str], coefficients.Rule],
               dtypes=DTYPES) -> list[dict]:
    """One row per (function, dtype), in table order."""
    return [
        {"function": name, "dtype": dtype, "switch": rule.switch, "order": rule.order,
         "max_error_eps": round(rule.max_error, 3), "closed_form": rule.form,
         "series": [f"{c.numerator}/{c.denominator}" for c in rule.series[: rule.order]]}
        for (name, dtype), rule in rules.items() if dtype in dtypes
    ]


def format_table(rows: list[dict]) -> str:
    head = ("function", "dtype", "switch θ", "series order", "max error (eps)", "closed form")
    body = [(r["function"], r["dtype"], f"{r['switch']:.2g}", str(r["order"]),
             f"{r['max_error_eps']:.3f}", r["closed_form"]) for r in rows]
    widths = [max(len(x[i]) for x in [head, *body]) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip()
             for row in [head, tuple("-" * w for w in widths), *body]]
    lines.append("")
    lines.append("θ < switch: Σ_{k<K} c_k θ^(2k) by Horner in θ² (K = series order, c_k exact, "
                 "see --json);")
    lines.append("θ ≥ switch: the closed form (verify.exemplary.coefficients; 'default' is the "
                 "first listed there)")
    lines.append("sim3_* rows: functions of λ; the switch is on |λ|, the series in powers of λ "
                 "(see --json)")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from verify.exemplary import coefficients

    dtypes = tuple(args.dtype or DTYPES)
    if args.write and not args.remeasure:
        raise UserError("--write replaces the committed table and needs --remeasure")
    if args.remeasure:
        from verify.exemplary import switches

        rules = switches.measure_all(DTYPES if args.write else dtypes)
        if args.write:
            switches.write(rules)
    else:
        try:
            rules = coefficients.rules()
        except (OSError, ValueError, KeyError) as exc:
            raise UserError(f"{coefficients.TABLE_PATH}: cannot read the switch table ({exc}); "
                            "regenerate it with `lieverify advise --remeasure --write`") from None
    rows = table_rows(rules, dtypes)
    if args.json:
        print(json.dumps({"rules": rows}, indent=1))
    else:
        print(format_table(rows))
    return 0
