"""Closed forms as text, LaTeX, Markdown and JSON (for ``lieverify derive GROUP``)."""

from __future__ import annotations

from typing import Any

import sympy as sp

from reference.symbolic import coefficients as co
from reference.symbolic.forms import BlockForm, Form, Product, Term

_TEXT = {"Phi": "Φ", "PhiT": "Φᵀ", "Rho": "P", "RhoT": "Pᵀ", "rho": "ρ", "phi": "φ",
         "phiphiT": "φφᵀ", "Jrho": "Jρ", "R_minus_RT": "(R − Rᵀ)", "R_plus_RT": "(R + Rᵀ)",
         "V_inv": "V⁻¹", "t": "t", "v": "v"}
_LATEX = {"Phi": r"\Phi", "PhiT": r"\Phi^{\top}", "Rho": r"\rho^{\wedge}",
          "RhoT": r"\rho^{\wedge\top}", "rho": r"\rho", "phi": r"\phi",
          "phiphiT": r"\phi\phi^{\top}", "Jrho": r"J\rho", "R_minus_RT": r"(R - R^{\top})",
          "R_plus_RT": r"(R + R^{\top})", "V_inv": r"V^{-1}", "t": "t", "v": "v"}


def _word(word: tuple[str, ...], table: dict[str, str], sep: str, power: str = "²") -> str:
    """Symbols in order, a repeated symbol as a square (ΦΦ → Φ²)."""
    out: list[str] = []
    i = 0
    while i < len(word):
        sym = table.get(word[i], word[i])
        if i + 1 < len(word) and word[i + 1] == word[i]:
            sym = f"{{{sym}}}^{{2}}" if power == "^2" else f"{sym}{power}"
            i += 1
        out.append(sym)
        i += 1
    return sep.join(out)


def _coef_text(c: str | sp.Rational) -> str:
    return c if isinstance(c, str) else str(c)


def term_text(t: Term) -> str:
    word = _word(t.word, _TEXT, "")
    c = _coef_text(t.coefficient)
    if not word:
        return f"{c}·I" if c != "1" else "I"
    return word if c == "1" else (f"−{word}" if c == "-1" else f"{c}·{word}")


def form_text(f: Form | Product | BlockForm | None) -> str:
    if f is None:
        return "0"
    if isinstance(f, BlockForm):
        return "[" + "; ".join(", ".join(form_text(b) for b in row) for row in f.rows) + "]"
    if isinstance(f, Product):
        inner = " ".join(f"({form_text(x)})" for x in f.factors)
        c = sp.Rational(f.coefficient)
        return inner if c == 1 else (f"−{inner}" if c == -1 else f"{c}·{inner}")
    text = " + ".join(term_text(t) for t in f.terms) or "0"
    return text.replace("+ -", "− ")


def _coef_latex(c: str | sp.Rational) -> str:
    if isinstance(c, str):
        return r"\mathrm{" + c.replace("_", r"\_") + "}"
    return sp.latex(sp.Rational(c))


def form_latex(f: Form | Product | BlockForm | None) -> str:
    if f is None:
        return "0"
    if isinstance(f, BlockForm):
        rows = r" \\ ".join(" & ".join(form_latex(b) for b in row) for row in f.rows)
        return r"\begin{pmatrix} " + rows + r" \end{pmatrix}"
    if isinstance(f, Product):
        inner = " ".join(rf"\left({form_latex(x)}\right)" for x in f.factors)
        c = sp.Rational(f.coefficient)
        return inner if c == 1 else (f"-{inner}" if c == -1 else f"{sp.latex(c)}\\,{inner}")
    parts = []
    for t in f.terms:
        word = _word(t.word, _LATEX, " ", "^2")
        c = _coef_latex(t.coefficient)
        parts.append((c if word == "" else (word if c == "1" else f"{c}\\,{word}"))
                     if word or c != "1" else "I")
    return " + ".join(parts).replace("+ -", "- ")


def _coefficients_used(forms: dict[str, Any]) -> list[str]:
    names: set[str] = set()
    for f in forms.values():
        names |= f.coefficient_names()
    return [n for n in co.COEFFICIENTS if n in names]


def group_document(group: str, latex: bool = False) -> dict[str, Any]:
    """JSON-ready closed forms of one group: every FORMS/LOG entry and its coefficients
    (``latex``: also each coefficient's definition in LaTeX, slow for Sim(3)'s)."""
    from reference.symbolic.derive import GROUP_MODULES

    module = GROUP_MODULES[group]
    forms = dict(module.FORMS)
    logs = dict(getattr(module, "LOG", {}))
    used = _coefficients_used({**forms, **logs})
    return {
        "group": group,
        "description": (module.__doc__ or "").strip(),
        "tangent_blocks": list(getattr(module, "TANGENT_BLOCKS", ())),
        "forms": {op: {"text": form_text(f), "latex": form_latex(f)} for op, f in forms.items()},
        "log": {k: {"text": form_text(f), "latex": form_latex(f)} for k, f in logs.items()},
        "coefficients": {
            n: {"definition": str(co.coefficient(n).definition),
                **({"latex": sp.latex(co.coefficient(n).definition)} if latex else {}),
                "variables": [str(v) for v in co.coefficient(n).variables],
                "description": co.coefficient(n).description,
                "singularities": [str(s) for s in co.coefficient(n).singularities]}
            for n in used
        },
    }


def group_markdown(doc: dict[str, Any]) -> str:
    lines = [f"# {doc['group']}", "", "| op | closed form |", "|---|---|"]
    for op, f in doc["forms"].items():
        lines.append(f"| `{op}` | {f['text']} |")
    if doc["log"]:
        lines += ["", "| log | |", "|---|---|"]
        lines += [f"| `{k}` | {f['text']} |" for k, f in doc["log"].items()]
    lines += ["", "| coefficient | definition | singular points |", "|---|---|---|"]
    for n, c in doc["coefficients"].items():
        sing = "; ".join(c["singularities"]) or "none"
        lines.append(f"| `{n}` | `{c['definition']}` | {sing} |")
    return "\n".join(lines) + "\n"


def group_latex(doc: dict[str, Any]) -> str:
    lines = [f"% {doc['group']}"]
    for op, f in doc["forms"].items():
        lines.append(rf"\text{{{op.replace('_', ' ')}}}: \quad {f['latex']} \\")
    for k, f in doc["log"].items():
        lines.append(rf"\text{{log {k}}}: \quad {f['latex']} \\")
    for n, c in doc["coefficients"].items():
        lines.append(rf"{_coef_latex(n)} = {c['latex']} \\")
    return "\n".join(lines) + "\n"


def group_text(doc: dict[str, Any]) -> str:
    lines = [doc["group"]]
    lines += [f"  {op:>14} = {f['text']}" for op, f in doc["forms"].items()]
    lines += [f"  {'log ' + k:>14} = {f['text']}" for k, f in doc["log"].items()]
    lines += [f"  {n:>14} := {c['definition']}" for n, c in doc["coefficients"].items()]
    return "\n".join(lines) + "\n"
