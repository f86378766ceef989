"""Upstream-ready bug reports: one Markdown file per defect, ``issues/<id>.md`` beside report.md.

Each holds the title, the versions (the target's and its library's, from the record), the
snippet in the library's own API, the value the certified reference gives, the value the library
returned, the error in eps, the θ range affected, the suggested fix, the lieverify command that
reruns the case, and a regression test for the library's own suite — pytest for a Python
library, a plain-assert C++ program for a C++ driver, a ``#[test]`` for a Rust one, a
``func Test…`` for a Go one, a ``node --test`` file for a JavaScript one, a plain Java program
exiting 1 on failure for a Java one — that holds
the certified expected value with the tolerance the finding is judged by
(``BOUND`` · max(κ, 1) eps, normwise): the library's present output fails it, and a fix that
reaches the exemplary implementation's error passes it.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from verify import atomic
from verify.report.defects import BOUND, DIAGNOSES

EPS = {"float64": 2.0**-52, "float32": 2.0**-23}


def _target(record: dict, name: str) -> dict:
    return next((t for t in record.get("targets", []) if t["name"] == name), {})


def versions(record: dict, name: str) -> list[str]:
    t = _target(record, name)
    out = [f"target `{name}` version {t.get('version', 'unknown')}"]
    a, d = t.get("adapter"), t.get("driver")
    env = t.get("environment") or {}
    if a:
        out.append(f"distribution `{a.get('distribution')}`; Python {env.get('python', '?')}, "
                   f"numpy {env.get('numpy', '?')}")
    if d:
        build = d.get("build") or {}
        out.append(", ".join(f"{k} {v}" for k, v in build.items()
                             if k not in ("source", "make", "cargo", "package")))
    out.append(f"lieverify {record.get('generator', {}).get('version', 'unknown')}, reference "
               f"{record.get('settings', {}).get('reference', {}).get('version', '?')}")
    return out


def tolerance(defect: dict, dtype: str) -> float:
    """Relative normwise tolerance: the bound the finding is judged by."""
    kappa = defect["reproducer"].get("condition")
    kappa = kappa if isinstance(kappa, (int, float)) and math.isfinite(kappa) else 1.0
    return BOUND * max(kappa, 1.0) * EPS[dtype]


def _safe(text: str) -> str:
    return re.sub(r"[^0-9A-Za-z]+", "_", text).strip("_").lower()


def worst(record: dict, defect: dict) -> dict:
    """The finding whose reproducer the defect carries."""
    fs = record.get("findings") or []
    return next((fs[i] for i in defect["findings"] if fs[i].get("reproducer")
                 == defect["reproducer"]), fs[defect["findings"][0]])


def _name(defect: dict) -> str:
    return _safe(f"{defect.get('_case', defect['cases'][0])}_"
                 f"{defect.get('_regime', defect['regimes'][0])}")


def python_test(defect: dict, source: str, dtype: str) -> str:
    r = defect["reproducer"]
    name = _name(defect)
    return f'''import json
import math

SNIPPET = {source!r}
EXPECTED = {r.get("expected_hi")!r}  # certified reference (lieverify), rounded to double
TOLERANCE = {tolerance(defect, dtype)!r}  # relative, normwise


def test_{name}_matches_certified_reference(capsys):
    exec(compile(SNIPPET, "reproducer", "exec"), {{"__name__": "__reproducer__"}})
    printed = capsys.readouterr().out.strip().splitlines()[-1]
    got = [float.fromhex(h) for h in json.loads(printed)]
    want = [float.fromhex(h) for h in EXPECTED]
    assert len(got) == len(want)
    assert all(math.isfinite(g) for g in got)
    diff = math.hypot(*(g - w for g, w in zip(got, want)))  # hypot: no underflow
    scale = max(math.hypot(*want), 2.2250738585072014e-308)
    assert diff / scale <= TOLERANCE
'''


def _c_array(hexes) -> str:
    return ", ".join(hexes)


def cpp_test(defect: dict, source: str, dtype: str) -> str:
    r = defect["reproducer"]
    want = r.get("expected_hi") or []
    marker = "    kernel(in, out);\n"
    if marker not in source:
        return ""
    head = source.split(marker)[0] + marker
    head = head.replace("#include <cstdio>", "#include <cassert>\n#include <cstdio>")
    n = len(want)
    check = f'''    // certified reference (lieverify), rounded; tolerance relative, normwise
    const double want[{n}] = {{{_c_array(want)}}};
    // long double (x87): no flush-to-zero of subnormals under -ffast-math; norms scaled by
    // their largest entry, so nothing underflows
    long double d[{n}], dmax = 0, wmax = 0, diff = 0, scale = 0;
    for (int i = 0; i < {n}; ++i) {{
        assert(std::isfinite(static_cast<double>(out[i])));
        d[i] = static_cast<long double>(out[i]) - static_cast<long double>(want[i]);
        dmax = std::fmax(dmax, std::fabs(d[i]));
        wmax = std::fmax(wmax, std::fabs(static_cast<long double>(want[i])));
    }}
    for (int i = 0; i < {n}; ++i) {{
        if (dmax > 0) diff += (d[i] / dmax) * (d[i] / dmax);
        if (wmax > 0) scale += (want[i] / wmax) * (want[i] / wmax);
    }}
    diff = dmax * std::sqrt(diff);
    scale = std::fmax(wmax * std::sqrt(scale), 2.2250738585072014e-308L);
    assert(diff / scale <= {tolerance(defect, dtype)!r}L);
    std::printf("ok\\n");
}}
'''
    return head + check


def rust_test(defect: dict, source: str, dtype: str) -> str:
    r = defect["reproducer"]
    want = r.get("expected_hi") or []
    m = re.search(r"\n    for v in &out \{.*", source, flags=re.S)
    if "fn main()" not in source or m is None:
        return ""
    name = _name(defect)
    body = source[: m.start()].replace(
        "fn main()", f"#[test]\nfn {name}_matches_certified_reference()")
    bits = ", ".join(f"f64::from_bits({_bits(h)})" for h in want)
    check = f'''
    // certified reference (lieverify), rounded to f64; tolerance relative, normwise
    let want: [f64; {len(want)}] = [{bits}];
    assert_eq!(out.len(), want.len());
    assert!(out.iter().all(|v| (*v as f64).is_finite()));
    // norms scaled by their largest entry: no underflow
    let norm = |v: &[f64]| {{
        let m = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        if m == 0.0 {{ 0.0 }} else {{ m * v.iter().map(|x| (x / m).powi(2)).sum::<f64>().sqrt() }}
    }};
    let d: Vec<f64> = out.iter().zip(want.iter()).map(|(g, w)| *g as f64 - w).collect();
    let diff = norm(&d);
    let scale = norm(&want).max(f64::MIN_POSITIVE);
    assert!(diff / scale <= {tolerance(defect, dtype)!r});
}}
'''
    return body + check


def go_test(defect: dict, source: str, dtype: str) -> str:
    """The Go snippet turned into a ``main_test.go`` (``go test``): its printing loop replaced
    by the check against the certified reference."""
    r = defect["reproducer"]
    want = r.get("expected_hi") or []
    loop = "\tfor _, v := range out {"
    if "func main() {" not in source or loop not in source:
        return ""
    name = "".join(w.capitalize() for w in _name(defect).split("_"))
    body = source[: source.index(loop)]
    body = body.replace('import (\n\t"fmt"\n\t"math"\n', 'import (\n\t"math"\n\t"testing"\n')
    body = body.replace("func main() {",
                        f"func Test{name}MatchesCertifiedReference(t *testing.T) {{")
    bits = "".join(f"\t\tmath.Float64frombits({_bits(h)}),\n" for h in want)
    tol = repr(tolerance(defect, dtype))
    check = f'''\t// certified reference (lieverify), rounded to float64; normwise tolerance
\twant := []float64{{
{bits}\t}}
\tif len(out) != len(want) {{
\t\tt.Fatalf("%d outputs, want %d", len(out), len(want))
\t}}
\t// norms scaled by their largest entry: no underflow
\tnorm := func(v []float64) float64 {{
\t\tm := 0.0
\t\tfor _, x := range v {{
\t\t\tm = math.Max(m, math.Abs(x))
\t\t}}
\t\tif m == 0 {{
\t\t\treturn 0
\t\t}}
\t\ts := 0.0
\t\tfor _, x := range v {{
\t\t\ts += (x / m) * (x / m)
\t\t}}
\t\treturn m * math.Sqrt(s)
\t}}
\td := make([]float64, len(out))
\tfor i := range out {{
\t\tif math.IsNaN(out[i]) || math.IsInf(out[i], 0) {{
\t\t\tt.Fatalf("output %d is %v", i, out[i])
\t\t}}
\t\td[i] = out[i] - want[i]
\t}}
\tif e := norm(d) / math.Max(norm(want), 0x1p-1022); e > {tol} {{
\t\tt.Fatalf("relative error %g above %g: got %v, want %v", e, {tol}, out, want)
\t}}
}}
'''
    return body + check


def js_test(defect: dict, source: str, dtype: str) -> str:
    """The Node snippet turned into a ``node --test`` file: its printing loop replaced by the
    check against the certified reference, entries in the snippet's row-major order."""
    r = defect["reproducer"]
    want = r.get("expected_hi") or []
    m = re.search(r"\nconst bits = new \w+\(out\.buffer\);\nfor \(const i of (\[[^\]]*\])\)",
                  source)
    first_import = source.find("\nimport ")
    if m is None or first_import < 0:
        return ""
    name = _name(defect).replace("_", " ")
    body = source[: m.start()]
    body = (body[:first_import] + "\nimport assert from 'node:assert/strict';"
            "\nimport test from 'node:test';" + body[first_import:])
    bits = ", ".join(f"{_bits(h)}n" for h in want)
    tol = repr(tolerance(defect, dtype))
    check = f"""
test('{name} matches the certified reference', () => {{
  // certified reference (lieverify), rounded to float64; tolerance relative, normwise
  const want = Array.from(new Float64Array(new BigUint64Array([{bits}]).buffer));
  const got = Array.from({m.group(1)}, (i) => out[i]);
  assert.equal(got.length, want.length);
  assert.ok(got.every(Number.isFinite), `not finite: ${{got}}`);
  // norms scaled by their largest entry: no underflow
  const norm = (v) => {{
    const top = Math.max(...v.map(Math.abs));
    return top === 0 ? 0 : top * Math.sqrt(v.reduce((a, x) => a + (x / top) ** 2, 0));
  }};
  const e = norm(got.map((g, i) => g - want[i])) / Math.max(norm(want), 2 ** -1022);
  assert.ok(e <= {tol}, `relative error ${{e}} above {tol}: got ${{got}}, want ${{want}}`);
}});
"""
    return body + check


def java_test(defect: dict, source: str, dtype: str) -> str:
    """The Java snippet turned into a plain check (no test framework): its printing loop
    replaced by the comparison with the certified reference; it prints ok and exits 0, or says
    why and exits 1."""
    r = defect["reproducer"]
    want = r.get("expected_hi") or []
    loop = "    for (double v : out) {"
    if "public static void main(String[] args) {" not in source or loop not in source:
        return ""
    body = source[: source.index(loop)]
    bits = "".join(f"        Double.longBitsToDouble({_bits(h)}L),\n" for h in want)
    tol = repr(tolerance(defect, dtype))
    check = f"""    // certified reference (lieverify), rounded; tolerance relative, normwise
    double[] want = {{
{bits}    }};
    if (out.length != want.length) {{
      fail(out.length + " outputs, want " + want.length);
    }}
    double[] d = new double[out.length];
    for (int i = 0; i < out.length; i++) {{
      if (!Double.isFinite(out[i])) {{
        fail("output " + i + " is " + out[i]);
      }}
      d[i] = out[i] - want[i];
    }}
    double e = norm(d) / Math.max(norm(want), Double.MIN_NORMAL);
    if (e > {tol}) {{
      fail("relative error " + e + " above {tol}: got " + java.util.Arrays.toString(out)
           + ", want " + java.util.Arrays.toString(want));
    }}
    System.out.println("ok");
  }}

  // norms scaled by their largest entry: no underflow
  static double norm(double[] v) {{
    double m = 0;
    for (double x : v) {{
      m = Math.max(m, Math.abs(x));
    }}
    if (m == 0) {{
      return 0;
    }}
    double s = 0;
    for (double x : v) {{
      s += (x / m) * (x / m);
    }}
    return m * Math.sqrt(s);
  }}

  static void fail(String why) {{
    System.out.println("FAIL: " + why);
    System.exit(1);
  }}
}}
"""
    return body + check


def _bits(h: str) -> str:
    import struct

    return f"0x{struct.unpack('<Q', struct.pack('<d', float.fromhex(h)))[0]:016x}"


def regression_test(record: dict, defect: dict) -> tuple[str, str]:
    """(language for the code fence, source), or ("", "") where the snippet does not allow one."""
    source = defect.get("snippet")
    if not source:
        return "", ""
    w = worst(record, defect)
    defect = {**defect, "_case": w["case"], "_regime": w["regime"]}
    dtype = w["dtype"]
    t = _target(record, defect["target"])
    if t.get("adapter"):
        return "python", python_test(defect, source, dtype)
    lang = ((t.get("driver") or {}).get("language") or "").lower()
    if "c++" in lang:
        return "cpp", cpp_test(defect, source, dtype)
    if "rust" in lang:
        return "rust", rust_test(defect, source, dtype)
    if lang == "go":
        return "go", go_test(defect, source, dtype)
    if lang == "javascript":
        return "javascript", js_test(defect, source, dtype)
    if lang == "java":
        return "java", java_test(defect, source, dtype)
    return "", ""


def _eps(x) -> str:
    return f"{x:.4g} eps" if isinstance(x, (int, float)) else "not finite"


def markdown(record: dict, defect: dict) -> str:
    """The bug report of one defect."""
    r = defect["reproducer"]
    findings = record.get("findings") or []
    command = next((findings[i]["command"] for i in defect["findings"]
                    if "command" in findings[i]), None)
    lines = [f"# {defect['target']}: {defect['title']}", "",
             f"lieverify defect `{defect['id']}` (rank {defect['severity']['rank']} in "
             f"{defect['target']}), {len(defect['findings'])} finding(s) in "
             f"{', '.join(defect['cases'])}; regimes {', '.join(defect['regimes'])}.", "",
             "## Versions", ""]
    lines += [f"- {v}" for v in versions(record, defect["target"])]
    lines += ["", "## What goes wrong", "",
              f"**{defect['diagnosis']}**: {DIAGNOSES.get(defect['diagnosis'], '')}.", "",
              f"Evidence: {defect['evidence']}.", "",
              f"Affected range: {defect['onset']['text'] or 'see the regimes above'}.", ""]
    if defect["scaling"].get("slope") is not None:
        lines += [f"Scaling: {defect['scaling']['kind']} (slope "
                  f"{defect['scaling']['slope']:+.2f} of log error vs log θ).", ""]
    lines += ["## Reproducer", ""]
    if defect.get("snippet"):
        lang = regression_test(record, defect)[0] or ""
        lines += [f"```{lang}", defect["snippet"].rstrip(), "```", ""]
    lines += [f"- input: `{r.get('input')}`",
              f"- expected (certified reference, rounded): `{r.get('expected')}`",
              f"- observed: `{r.get('got')}`",
              f"- error: {_eps(r.get('error_eps'))} normwise"
              + (f", κ = {r['condition']:.3g}, excess {_eps(r.get('excess_eps'))}"
                 if isinstance(r.get("condition"), (int, float)) else ""),
              ""]
    if command:
        lines += ["Rerun with lieverify:", "", "```sh", command, "```", ""]
    lines += ["## Suggested fix", "", defect["fix"]["text"] + ".", ""]
    ex = defect["fix"].get("exemplary_error_eps")
    if ex is not None:
        lines += [f"The exemplary implementation (lieverify's built-in `exemplary` target) gives "
                  f"{ex:.3g} eps at this point.", ""]
    lang, test = regression_test(record, defect)
    if test:
        lines += ["## Regression test", "", f"```{lang}", test.rstrip(), "```", ""]
    return "\n".join(lines)


def write_all(out, record: dict) -> list[Path]:
    """Every defect's report into ``out/issues/`` (atomically); stale ones removed."""
    folder = Path(out) / "issues"
    existed = folder.is_dir()
    written = []
    try:
        for d in record.get("defects") or []:
            written.append(atomic.write_text(Path(out) / d["issue_file"], markdown(record, d)))
    except BaseException:
        if not existed and folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()  # nothing half-written: no empty folder left behind either
        raise
    if folder.is_dir():
        keep = {p.resolve() for p in written}
        for p in folder.glob("*.md"):
            if p.resolve() not in keep:
                p.unlink()
    return written
