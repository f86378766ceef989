"""Test vectors for any language: reference inputs and outputs as JSON Lines, CSV or NPZ.

Floats are written as C99 hex floats (Python's ``float.hex``: ``0x1.921fb54442d18p+1``), which
``strtod``/``strtof`` in C and C++, ``parse(Float64, s)`` in Julia and ``float.fromhex`` in
Python read exactly. See the format specification in the README ("Test vectors").
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from reference import ops
from reference.conventions import Convention
from reference.precise.types import Status
from verify import atomic, jsonout
from verify.errors import UserError
from verify.sampling import inputs as sampling
from verify.sampling.sampleset import Case, SampleSet
from verify.truth import Settings, TruthSet, sample_sets, truth_set

FORMAT = "lieverify-vectors"
FORMAT_VERSION = 1
FORMATS = ("jsonl", "csv", "npz")
DECIMAL_DIGITS = 32
"""Significant digits of ``output_decimal`` (certified by the reference to half a unit in the
last place)."""

STATUS_NAMES = {int(s): s.name.lower() for s in Status}

_HEX = re.compile(
    r"^(?P<sign>[+-]?)0[xX](?P<int>[0-9a-fA-F]*)(?:\.(?P<frac>[0-9a-fA-F]*))?"
    r"(?:[pP](?P<exp>[+-]?\d+))?$"
)
_NONFINITE = re.compile(r"^[+-]?(inf|infinity|nan)$", re.IGNORECASE)


# ---- hex floats --------------------------------------------------------------------------------

def hexf(x: float) -> str | None:
    """``float.hex`` of a finite value; None for NaN/inf (written as JSON null)."""
    x = float(x)
    return x.hex() if math.isfinite(x) else None


def hexf_any(x: float) -> str:
    """``float.hex``, also for inf ("inf") and NaN ("nan"), as ``strtod`` reads them."""
    return float(x).hex()


def parse_hex(text: str) -> float:
    """The float64 whose value is exactly the hex float ``text``.

    Raises ValueError when ``text`` is not a hex float, is not finite, or names a value that
    is not exactly a float64 (a hex string with too many digits would otherwise be rounded
    silently).
    """
    if _NONFINITE.match(text.strip()):
        raise ValueError(f"non-finite value {text!r}")
    m = _HEX.match(text.strip())
    if not m or not (m["int"] or m["frac"]):
        raise ValueError(f"malformed hex float {text!r} (expected e.g. '0x1.8p-3')")
    digits, frac = (m["int"] or "") + (m["frac"] or ""), m["frac"] or ""
    exact = Fraction(int(digits, 16), 16 ** len(frac)) * Fraction(2) ** int(m["exp"] or 0)
    if m["sign"] == "-":
        exact = -exact
    try:
        value = float.fromhex(text.strip())
    except OverflowError:
        raise ValueError(f"hex float {text!r} is out of the float64 range") from None
    if Fraction(value) != exact:
        raise ValueError(f"hex float {text!r} is not exactly representable as a float64")
    return value


# ---- building ----------------------------------------------------------------------------------

def settings(decimal_digits: int = DECIMAL_DIGITS) -> Settings:
    return Settings(decimal_digits=decimal_digits)


def sampled(case: Case, n: int | None = None, seed: int = 0, *,
            digits: int = DECIMAL_DIGITS, **kwargs) -> TruthSet:
    """Reference vectors at ``n`` sampled points (``kwargs`` as for ``verify.truth.truth_sets``);
    ``digits`` 0: no ``output_decimal`` (the certified decimal strings are most of the cost of
    a cheap operation's vectors)."""
    s = sample_sets([(case, n)], seed, **kwargs)[0]
    return truth_set(s, settings=settings(digits), **kwargs)


def off_group(case: Case, inputs: Sequence[np.ndarray]
              ) -> tuple[int, int, str, float, float] | None:
    """The first given point whose element or quaternion input is farther from the group than
    rounding can put it: (point, input index, kind, defect, tolerance), or None. The defect is the
    metrics' (‖RᵀR − I‖_F of the rotation block, scale-free for Sim(3)'s sR form; |‖q‖² − 1|
    for a quaternion), exact (double-double); the tolerance is √eps of the dtype (1.5e-8 in
    float64, 3.5e-4 in float32): far beyond what rounding a group element or composing a few
    leaves, and a matrix or quaternion past it is another input than the user meant, which the
    reference would silently project."""
    from verify import metrics

    tol = math.sqrt(metrics.EPS[case.dtype])
    for k, kind in enumerate(case.spec.inputs):
        if kind not in ("element", "quaternion"):
            continue
        values = np.asarray(inputs[k], np.float64)
        part = metrics.rotation_part(case.group, kind, case.convention, values)
        if part is None:
            continue
        form, block = part
        defect = metrics._defect(form, block)
        bad = np.flatnonzero(~(defect <= tol))
        if bad.size:
            i = int(bad[0])
            return i, k, kind, float(defect[i]), tol
    return None


def given(case: Case, inputs: Sequence[np.ndarray], *, where: Sequence[str] | None = None,
          digits: int = DECIMAL_DIGITS, **kwargs) -> TruthSet:
    """Reference vectors at given inputs. An element or quaternion input farther from the
    group than rounding explains (``off_group``), or a point the reference rejects (a
    singular block, say), raises UserError naming ``where[i]`` (e.g. ``file:line``)."""
    off = off_group(case, inputs)
    if off is not None:
        i, k, kind, defect, tol = off
        place = where[i] if where is not None else f"point {i}"
        quaternion = kind == "quaternion" or case.group == "S3" or (
            case.group in ("SE3", "Sim3") and case.convention.rotation_form == "quaternion")
        what = "|‖q‖² − 1|" if quaternion else "‖RᵀR − I‖_F"
        raise UserError(
            f"{place}: input {k} ({kind}) is not in {case.group}: {what} = {defect:.3g}, more "
            f"than rounding explains (tolerance √eps = {tol:.2g}); the reference would answer "
            "for its projection onto the group, not for this input: normalise or "
            "orthogonalise it first")
    samples = sampling.from_inputs(case, inputs)
    try:
        return truth_set(samples, settings=settings(digits), **kwargs)
    except ValueError:
        i, msg = _first_rejected(samples)
        place = where[i] if where is not None else f"point {i}"
        raise UserError(f"{place}: the reference rejects this input: {msg}") from None


def _first_rejected(samples: SampleSet) -> tuple[int, str]:
    from reference.precise import evaluate

    c = samples.case
    for i in range(samples.n):
        try:
            evaluate(c.group, c.op, [a[i:i + 1] for a in samples.inputs], c.convention,
                     dtype=c.dtype, **settings().kwargs())
        except ValueError as e:
            return i, str(e)
    raise AssertionError("a chunk failed but no single point does")  # pragma: no cover


# ---- writing -----------------------------------------------------------------------------------

def header(truth: TruthSet) -> dict[str, object]:
    """The metadata every format carries (JSONL's first line, CSV's comment, NPZ's ``header``)."""
    c, s = truth.case, truth.samples
    op = c.spec
    return {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "group": c.group,
        "op": c.op,
        "definition": op.definition,
        "convention": c.convention.to_dict(),
        "dtype": c.dtype,
        "inputs": [{"kind": k, "size": z} for k, z in zip(op.inputs, c.input_sizes())],
        "output": {"kind": op.output, "size": c.output_size()},
        "layout": "matrices row-major; vectors in the convention's order",
        "n": s.n,
        "seed": s.seed,
        "sampler": s.spec.get("sampler"),
        "reference": {"version": truth.reference_version, **truth.settings.kwargs()},
        "statuses": STATUS_NAMES,
        "counts": truth.counts(),
    }


@dataclass(frozen=True)
class Row:
    index: int
    inputs: list[list[str]]
    output: list[str | None]
    decimal: list[str | None]
    radius: list[str]
    status: str
    branch_cut: bool
    regime: str


def rows(truth: TruthSet) -> Iterator[Row]:
    s = truth.samples
    dec = truth.decimal
    for i in range(s.n):
        status = STATUS_NAMES[int(truth.status[i])]
        usable = status != "undefined"
        out = [hexf(x) if usable else None for x in truth.rounded[i]]
        if dec is not None and status == "certified":
            decimal = [str(d) for d in dec[i]]
        else:
            decimal = [None] * len(out)
        yield Row(i, [[float(x).hex() for x in a[i]] for a in s.inputs], out, decimal,
                  [hexf_any(r) for r in truth.radius[i]], status, bool(truth.branch_cut[i]),
                  str(s.regimes[i]))


def write_jsonl(truth: TruthSet, f) -> None:
    f.write(jsonout.dumps(header(truth), ensure_ascii=False) + "\n")
    for r in rows(truth):
        f.write(jsonout.dumps({
            "i": r.index, "input": r.inputs, "output": r.output, "output_decimal": r.decimal,
            "radius": r.radius, "status": r.status, "branch_cut": r.branch_cut,
            "regime": r.regime,
        }) + "\n")


def csv_columns(truth: TruthSet) -> list[str]:
    c = truth.case
    cols = ["i", "regime", "status", "branch_cut"]
    for k, size in enumerate(c.input_sizes()):
        cols += [f"input{k}_{j}" for j in range(size)]
    m = c.output_size()
    cols += [f"output_{j}" for j in range(m)]
    cols += [f"output_decimal_{j}" for j in range(m)]
    cols += [f"radius_{j}" for j in range(m)]
    return cols


def write_csv(truth: TruthSet, f) -> None:
    f.write(f"# {jsonout.dumps(header(truth), ensure_ascii=False)}\n")
    w = csv.writer(f, lineterminator="\n")
    w.writerow(csv_columns(truth))
    for r in rows(truth):
        w.writerow([r.index, r.regime, r.status, int(r.branch_cut)]
                   + [x for a in r.inputs for x in a]
                   + ["" if x is None else x for x in r.output]
                   + ["" if x is None else x for x in r.decimal] + r.radius)


def npz_arrays(truth: TruthSet) -> dict[str, np.ndarray]:
    s = truth.samples
    arrays = {"header": np.frombuffer(jsonout.dumps(header(truth)).encode(), dtype=np.uint8)}
    for k, a in enumerate(s.inputs):
        arrays[f"input{k}"] = a
    undefined = truth.status == Status.UNDEFINED
    out = truth.rounded.copy()
    out[undefined] = np.nan
    arrays["output"] = out
    dec = truth.decimal if truth.decimal is not None else np.full(out.shape, "", dtype="<U1")
    dec = np.where((truth.status == Status.CERTIFIED)[:, None], dec, "")
    # ASCII by construction (digits, sign, point, exponent): the cast is the encoding, in C
    arrays["output_decimal"] = np.asarray(dec, dtype=str).astype(np.bytes_)
    arrays["radius"] = truth.radius.astype(np.float64)
    arrays["status"] = truth.status.astype(np.int8)
    arrays["branch_cut"] = truth.branch_cut.astype(np.uint8)
    arrays["regime"] = np.asarray(s.regimes, dtype=str).astype(np.bytes_)
    return arrays


def write(truth: TruthSet, path: str | Path, fmt: str | None = None) -> Path:
    """Write ``truth`` to ``path`` atomically in ``fmt`` (default: from the suffix)."""
    path = Path(path)
    fmt = fmt or format_of(path)
    if fmt == "npz":
        buf = io.BytesIO()
        np.savez(buf, **npz_arrays(truth))
        return atomic.write_bytes(path, buf.getvalue())
    if fmt in ("jsonl", "csv"):
        text = io.StringIO()
        (write_jsonl if fmt == "jsonl" else write_csv)(truth, text)
        return atomic.write_text(path, text.getvalue())
    raise UserError(f"unknown format {fmt!r}; expected one of {', '.join(FORMATS)}")


def format_of(path: Path) -> str:
    suffix = path.suffix.lower().lstrip(".")
    if suffix in FORMATS:
        return suffix
    raise UserError(f"{path}: cannot tell the format from the suffix {path.suffix!r}; "
                    f"give --format ({', '.join(FORMATS)})")


# ---- reading -----------------------------------------------------------------------------------

def _number(value: object, dtype: str, place: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise UserError(f"{place}: {value!r} is not a number (expected a hex float string)")
    if isinstance(value, str):
        try:
            x = parse_hex(value)
        except ValueError as e:
            raise UserError(f"{place}: {e}") from None
    else:
        x = float(value)  # a JSON number: the float64 nearest its decimal value
        if not math.isfinite(x):
            raise UserError(f"{place}: non-finite value {value!r}")
    if dtype == "float32" and float(np.float32(x)) != x:
        raise UserError(f"{place}: {value!r} is not exactly a float32 value")
    return x


def read_inputs(path: str | Path, case: Case) -> tuple[list[np.ndarray], list[str]]:
    """The ``input`` field of each point of a JSON Lines file, checked against ``case``.

    Returns one (n, size) array per input kind and a ``file:line`` per point. A header line
    (``"format": "lieverify-vectors"``) is checked for group and op and otherwise skipped;
    blank lines are skipped. Every problem raises UserError naming the file and line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise UserError(f"{path}: cannot read the inputs file: {e}") from None
    kinds, sizes = case.spec.inputs, case.input_sizes()
    columns: list[list[list[float]]] = [[] for _ in kinds]
    where: list[str] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        place = f"{path}:{lineno}"
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as e:
            raise UserError(f"{place}: not valid JSON ({e.msg} at column {e.colno})") from None
        if not isinstance(obj, dict):
            raise UserError(f"{place}: expected a JSON object with an \"input\" field")
        if obj.get("format") == FORMAT:
            if (obj.get("group"), obj.get("op")) != (case.group, case.op):
                raise UserError(f"{place}: the file is for {obj.get('group')}.{obj.get('op')}, "
                                f"not {case.group}.{case.op}")
            theirs = obj.get("convention")
            if theirs is not None and theirs != case.convention.to_dict():
                # same sizes, other meaning (e.g. [ρ, φ] read as [φ, ρ]): refuse, never guess
                given_key = ",".join(f"{k}={v}" for k, v in theirs.items())
                raise UserError(f"{place}: the file's inputs are in convention {given_key}, "
                                f"not {case.convention.key()}; pass --convention {given_key}")
            continue
        if "input" not in obj:
            raise UserError(f"{place}: no \"input\" field")
        value = obj["input"]
        if not isinstance(value, list) or len(value) != len(kinds):
            got = len(value) if isinstance(value, list) else type(value).__name__
            flat = isinstance(value, list) and not any(isinstance(v, list) for v in value)
            hint = " (each value is a list itself: {\"input\": [[x, y, ...]]})" if flat else ""
            raise UserError(f"{place}: \"input\" must be a list of {len(kinds)} value(s) "
                            f"({', '.join(kinds)}) for {case.group}.{case.op}; got {got}{hint}")
        for k, (kind, size, v) in enumerate(zip(kinds, sizes, value)):
            if not isinstance(v, list) or len(v) != size:
                got = len(v) if isinstance(v, list) else type(v).__name__
                raise UserError(
                    f"{place}: input {k} ({kind}) must have {size} numbers for "
                    f"{case.group}.{case.op} under {case.convention.key()}; got {got}")
            columns[k].append([_number(x, case.dtype, f"{place}: input {k} ({kind})[{j}]")
                               for j, x in enumerate(v)])
        where.append(place)
    if not where:
        raise UserError(f"{path}: no input lines")
    dt = np.dtype(case.dtype)
    return [np.array(c, dtype=np.float64).astype(dt) for c in columns], where


def read_jsonl(path: str | Path) -> tuple[dict, list[dict]]:
    """A vectors JSON Lines file as (header, point objects)."""
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    return (jsonout.loads_strict(lines[0]),
            [jsonout.loads_strict(x) for x in lines[1:] if x.strip()])


def case_of(group: str, op: str, dtype: str = "float64", convention: str | Convention = ""
            ) -> Case:
    """The Case named on a command line (bad names raise UserError)."""
    try:
        conv = convention if isinstance(convention, Convention) else Convention.parse(convention)
    except ValueError as e:
        raise UserError(f"--convention {convention!r}: {e}") from None
    try:
        return Case(group, op, dtype, conv)
    except ops.UnknownOpError as e:
        raise UserError(str(e)) from None
    except ValueError as e:
        raise UserError(f"--dtype: {e}") from None


__all__ = [
    "DECIMAL_DIGITS", "FORMAT", "FORMATS", "FORMAT_VERSION", "case_of", "given", "header",
    "hexf", "parse_hex", "read_inputs", "read_jsonl", "sampled", "write",
]
