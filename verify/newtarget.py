"""The target file ``lieverify new-target NAME`` writes: where a library's maintainer starts.

``render(name, shown)`` is the file's text: the conventions declared (every field of
``reference.conventions.Convention`` with its allowed values and their meaning, from
``verify.catalogue``), one operation wired and passing the gate as written (SO3 exp, Rodrigues
in plain numpy with a Taylor branch near 0), and every other operation of the catalogue as a
commented-out stub with its inputs' and output's kinds and sizes. The stubs and layouts come
from ``verify.catalogue.listing`` (what ``lieverify ops`` prints), so the file stays in step
with the catalogue. ``write`` refuses to overwrite a file unless forced, and writes atomically.
"""

from __future__ import annotations

import re
import shlex
import textwrap
from dataclasses import fields
from pathlib import Path

from reference.conventions import NOTE, Convention
from verify import atomic, catalogue
from verify.errors import UserError

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_-]{0,63}")
"""A target name: a letter or '_', then letters, digits, '_' or '-' (64 characters at most)."""

WIRED = ("SO3", "exp")
"""The operation the file offers as written."""

WIDTH = 88
"""The file's lines fit in this width (the common linters' default)."""

WIRED_SOURCE = '''\
def hat(phi):
    """(n, 3) vectors -> (n, 3, 3) skew matrices: hat(phi) @ v = phi × v."""
    x, y, z = phi[:, 0], phi[:, 1], phi[:, 2]
    o = np.zeros_like(x)
    return np.stack([o, -z, y, z, o, -x, -y, x, o], axis=1).reshape(-1, 3, 3)


SO3_EXP_TAYLOR = 1e-3
"""Below this angle the series of sin θ/θ and (1 − cos θ)/θ² to θ⁴ are exact to
rounding (the first term left out is below 1e-19 of the sum)."""


@target.op("SO3", "exp")
def so3_exp(phi):
    """Exp(φ) by Rodrigues: R = I + a φ^ + b φ^², with θ = ‖φ‖,
    a = sin θ / θ and b = (1 − cos θ) / θ²."""
{layout}
    theta2 = np.sum(phi * phi, axis=1)
    theta = np.sqrt(theta2)
    small = theta < SO3_EXP_TAYLOR
    t = np.where(small, 1.0, theta)  # safe to divide by where the closed forms apply
    half = 0.5 * t
    a_series = 1.0 - theta2 / 6.0 * (1.0 - theta2 / 20.0)
    b_series = 0.5 - theta2 / 24.0 * (1.0 - theta2 / 30.0)
    a = np.where(small, a_series, np.sin(t) / t)
    # (1 − cos θ)/θ² = ½ (sin(θ/2) / (θ/2))²: no cancellation, unlike 1 − cos θ
    b = np.where(small, b_series, 0.5 * (np.sin(half) / half) ** 2)
    k = hat(phi)
    r = np.eye(3, dtype=phi.dtype) + a[:, None, None] * k + b[:, None, None] * (k @ k)
    return r.reshape(-1, 9)
'''


def check_name(name: str) -> str:
    """``name`` if it is a usable target name, else a UserError saying what one looks like."""
    if not NAME.fullmatch(name):
        raise UserError(f"name {name!r} is not a target name: use a letter or '_' first, then "
                        f"letters, digits, '_' or '-' (at most 64), e.g. 'mylib'")
    return name


def default_output(name: str) -> Path:
    """Where the file goes without ``--output``: ``./NAME_target.py``."""
    return Path(f"{name}_target.py")


def check_output_path(path: Path, force: bool) -> None:
    """A UserError naming ``path`` when it cannot take the file: not a ``.py`` file (a target
    file is named as ``PATH.py:target``), a directory, or a file that exists (unless
    ``force``)."""
    if path.suffix != ".py":
        raise UserError(f"--output {path}: a target file must end in .py (it is named as "
                        f"{path.with_suffix('.py')}:target)")
    if path.is_dir():
        raise UserError(f"{path} is a directory; name a .py file with --output")
    if path.exists() and not force:
        raise UserError(f"{path} exists; pass --force to overwrite it")


def write(path: Path, text: str, force: bool = False) -> Path:
    """Write ``text`` to ``path`` atomically, after ``check_output_path``."""
    check_output_path(path, force)
    try:
        return atomic.write_text(path, text)
    except OSError as exc:
        raise UserError(f"{path}: cannot be written ({exc.strerror or exc})") from None


def render(name: str, shown: str) -> str:
    """The target file for ``name``; ``shown`` is its path as the commands in it name it."""
    data = catalogue.listing(None, NOTE)
    wired = next(o for o in data["ops"] if (o["group"], o["op"]) == WIRED)
    head = "\n\n".join([_docstring(name, shown), _imports(), _conventions(data)])
    parts = [head, _target(name), WIRED_SOURCE.format(layout=_layout(wired)), _stubs(data)]
    return "\n\n\n".join(part.rstrip("\n") for part in parts) + "\n"


def _comment(text: str, indent: str = "", hang: str = "") -> list[str]:
    """``text`` as ``#`` comment lines wrapped at ``WIDTH``, after ``indent``; lines after the
    first further indented by ``hang``."""
    return textwrap.wrap(text, WIDTH, initial_indent=f"{indent}# ",
                         subsequent_indent=f"{indent}# {hang}", break_on_hyphens=False)


def _docstring(name: str, shown: str) -> str:
    spec = shlex.quote(f"{shown}:target")
    intro = (f"Written by `lieverify new-target {name}`. As written it offers one operation, "
             f"{'.'.join(WIRED)} (Rodrigues in plain numpy), and passes the gate: put your "
             f"library's functions in its place, and uncomment the stubs below for what else "
             f"your library offers (what a target does not offer is skipped and listed, never "
             f"counted). Measure it (per-regime errors in eps against the reference), gate it "
             f"(exit 0 within bounds, 1 past them), list the catalogue:")
    layout = ("Each operation is a batched numpy function: one (n, size) array per input, in "
              "the case's dtype, returning an (n, size) array; matrices row-major, vectors in "
              "the convention's order.")
    return "\n".join([
        f'"""{name}: a lieverify target (the float code lieverify measures).', "",
        *textwrap.wrap(intro, WIDTH), "",
        f"    lieverify check {spec}", f"    lieverify gate {spec}",
        "    lieverify ops [GROUP] [--convention K=V,...]", "",
        *textwrap.wrap(layout, WIDTH), '"""'])


def _imports() -> str:
    return ("import numpy as np\n"
            "from reference.conventions import Convention\n"
            "from verify.targets import Target")


def _conventions(data: dict) -> str:
    """``CONVENTION = Convention(...)`` with every field, its allowed values and meaning."""
    lines = _comment("How your library lays values out (reference.conventions.Convention). An "
                     "operation reads only the fields `lieverify ops` lists for it; the others "
                     "can take any value.")
    lines.append("CONVENTION = Convention(")
    for field in fields(Convention):
        info = data["fields"][field.name]
        lines += _comment(f"{field.name}: {' | '.join(info['values'])} (default "
                          f"{info['default']}) — {info['meaning']}", indent="    ", hang="  ")
        lines.append(f'    {field.name}="{getattr(NOTE, field.name)}",')
    lines.append(")")
    return "\n".join(lines)


def _target(name: str) -> str:
    return (f"target = Target(\n"
            f"    \"{name}\",\n"
            f"    \"0.1\",  # your library's version, e.g. mylib.__version__\n"
            f"    convention=CONVENTION,\n"
            f"    dtypes=(\"float64\",),  # add \"float32\" where your code computes in it\n"
            f")")


def _layout(entry: dict, indent: str = "    ") -> str:
    """An operation's inputs and output with their sizes, and the convention fields it reads,
    as two comment lines (``# in: tangent (n, 3); out: element (n, 9)``)."""
    ins = ", ".join(f"{i['kind']} (n, {i['size']})" for i in entry["inputs"])
    read = ", ".join(entry["convention_fields"]) or "none"
    return (f"{indent}# in: {ins}; out: {entry['output']['kind']} (n, "
            f"{entry['output']['size']})\n{indent}# convention fields read: {read}")


def _parameters(entry: dict) -> list[str]:
    """Argument names from the inputs' kinds, numbered where a kind repeats."""
    kinds = [i["kind"] for i in entry["inputs"]]
    return [f"{k}{kinds[:n].count(k) + 1}" if kinds.count(k) > 1 else k
            for n, k in enumerate(kinds)]


def _stub(entry: dict) -> str:
    """One operation as a commented-out function to wire."""
    group, op = entry["group"], entry["op"]
    return "\n".join([
        f'# @target.op("{group}", "{op}")',
        f"# def {group.lower()}_{op.lower()}({', '.join(_parameters(entry))}):",
        f'#     """{entry["definition"]}."""',
        _layout(entry, indent="#     "),
        "#     raise NotImplementedError",
    ])


def _stubs(data: dict) -> str:
    """Every operation but ``WIRED``, per group, after what each kind of value is."""
    lines = ["# " + "-" * (WIDTH - 2)]
    lines += _comment("The rest of the catalogue (reference/ops.py, as `lieverify ops` prints "
                      "it): uncomment what your library offers and wire it. Sizes are floats "
                      "per point in the convention as written above (the note's); `lieverify "
                      "ops GROUP --convention K=V,...` gives them for yours. Kinds of value:")
    for kind, meaning in data["kinds"].items():
        lines += _comment(f"- {kind}: {meaning}", hang="  ")
    for group in data["groups"]:
        lines += ["", *_comment(f"{group['name']}: {group['description']} (dof "
                                f"{group['dof']})")]
        for entry in data["ops"]:
            if entry["group"] == group["name"] and (entry["group"], entry["op"]) != WIRED:
                lines += ["#", _stub(entry)]
    return "\n".join(lines)
