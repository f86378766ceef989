"""``lieverify derive``: exact Taylor coefficients and derived closed forms.

    lieverify derive taylor NAME --order N [--json]
    lieverify derive GROUP [--json | --latex | --markdown]       (GROUP: SO2 SE2 SO3 SE3 Sim3 S3)
    lieverify derive all [--order N] [--no-cache] [--json]       (derive and prove everything)
"""

from __future__ import annotations

import argparse
import json
import sys

from reference.symbolic import coefficients as co
from reference.symbolic import derive as dv
from reference.symbolic import render
from verify.errors import UserError

help = "exact Taylor coefficients (taylor NAME --order N) and derived closed forms (GROUP, all)"

DEFAULT_ORDER = 12


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("target", metavar="TARGET",
                        help=f"taylor, all, or a group: {', '.join(dv.GROUP_MODULES)}")
    parser.add_argument("name", nargs="?", metavar="NAME",
                        help="coefficient name for `taylor` (A, B, C, D, …)")
    parser.add_argument("--order", default=None, metavar="N",
                        help=f"highest power kept (default {DEFAULT_ORDER})")
    out = parser.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="machine-readable JSON")
    out.add_argument("--latex", action="store_true", help="LaTeX (groups)")
    out.add_argument("--markdown", action="store_true", help="Markdown tables (groups)")
    parser.add_argument("--no-cache", action="store_true", help="`all`: do not use the cache")


def _order(text: str | None) -> int:
    if text is None:
        return DEFAULT_ORDER
    try:
        return dv.check_order(int(str(text), 10))
    except ValueError:
        raise UserError(
            f"--order: expected an integer in 0..{dv.MAX_ORDER}, got {text!r}") from None


def taylor_document(name: str, order: int) -> dict:
    """{"name", "definition", "coefficients"} with coefficients[k] the exact θ^k coefficient."""
    try:
        c = co.coefficient(name)
    except KeyError:
        raise UserError(
            f"unknown coefficient {name!r}; known: {', '.join(co.COEFFICIENTS)}") from None
    doc = {"name": name, "definition": str(c.definition),
           "variables": [str(v) for v in c.variables], "description": c.description,
           "singularities": [str(s) for s in c.singularities],
           "general_term": None if c.general_term is None else str(c.general_term)}
    try:
        if len(c.variables) == 2:
            # coefficients[k]: θ^k coefficient, an exact function of λ
            doc["coefficients"] = [str(x) for x in co.series_in(name, co.THETA, order)]
            biv = co.bivariate(name, order)
            doc["bivariate"] = {f"{i},{j}": str(v) for (i, j), v in biv.items()}
        elif c.variables == (co.LAM,):
            doc["coefficients"] = [str(x) for x in co.series_in(name, co.LAM, order)]
        else:
            doc["coefficients"] = [str(x) for x in co.taylor(name, order)]
    except ValueError as exc:  # a pole at 0 (SingularError) has no Taylor series
        raise UserError(f"coefficient {name!r} has no Taylor series at 0: {exc}") from None
    if c.general_term is not None and c.variables == (co.THETA,):
        proof = dv.prove_coefficient(name, order)["proof"]
        doc["proof"] = proof
    return doc


def _print_taylor(doc: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(doc, ensure_ascii=False, indent=2))
        return
    var = doc["variables"][0]
    print(f"{doc['name']} = {doc['definition']}")
    for k, c in enumerate(doc["coefficients"]):
        if c != "0":
            print(f"  {var}^{k}: {c}")
    if doc.get("proof"):
        print(f"  proof: {doc['proof']['method']} ({doc['proof']['detail']})")


def run(args: argparse.Namespace) -> int:
    target = args.target
    if target == "taylor":
        if not args.name:
            raise UserError("derive taylor: missing NAME (e.g. `lieverify derive taylor D "
                            "--order 8`)")
        if args.latex or args.markdown:
            raise UserError("derive taylor: only --json is supported")
        _print_taylor(taylor_document(args.name, _order(args.order)), args.json)
        return 0
    if args.name is not None:
        raise UserError(f"derive {target}: unexpected argument {args.name!r}")
    if target == "all":
        summary = dv.derive_all(_order(args.order), cache=not args.no_cache)
        if args.json:
            print(json.dumps(summary, ensure_ascii=False, indent=1))
        else:
            failed = [f"{g}:{p['op']}:{p['word']}" for g, d in summary["groups"].items()
                      for p in d["parts"] if not p["ok"]]
            print(f"derived {len(summary['coefficients'])} coefficients and "
                  f"{len(summary['groups'])} groups to order {summary['order']} in "
                  f"{summary['seconds']:.2f} s ({'cached' if summary['cached'] else 'computed'})"
                  f"; {'all proofs hold' if summary['ok'] else 'FAILED: ' + ', '.join(failed)}")
        return 0 if summary["ok"] else 1
    if target not in dv.GROUP_MODULES:
        raise UserError(f"unknown derive target {target!r}; expected taylor, all or one of "
                        f"{', '.join(dv.GROUP_MODULES)}")
    if args.order is not None:
        raise UserError(f"derive {target}: --order applies to taylor and all only")
    doc = render.group_document(target, latex=args.latex)
    if args.json:
        text = json.dumps(doc, ensure_ascii=False, indent=2) + "\n"
    elif args.latex:
        text = render.group_latex(doc)
    elif args.markdown:
        text = render.group_markdown(doc)
    else:
        text = render.group_text(doc)
    sys.stdout.write(text)
    return 0
