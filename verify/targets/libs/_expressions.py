"""The one implementation behind every Python adapter that is a table of public-API expressions.

An adapter module declares what is specific to its library (the pins, the import lines, the
expressions, the conventions, the dtypes) in one ``Library`` record; this module builds the
``Target`` from it and writes the stand-alone snippet of a finding, so that a new Python
library is one file of declarations plus the code that truly differs.

An expression is the source of the one public call a user makes, either on the input batches
(``per_point=False``: the (n, size) arrays named by ``arguments``, ``x0, x1, x2`` by default) or
on one point at a time (``per_point=True``: the 1-D rows, ``p, v, t`` by default, the loop over
the batch part of what is measured). An op takes as many of these names as it has inputs (the
catalogue's: interpolate and slerp have three, element, element and the scalar t).
The adapter does no arithmetic: each output is only converted
to a float64 array (no rounding: every library here returns float64) and reshaped to
(n, output size). The snippet runs the same import lines and the same expression on one point
and prints a JSON list of the output entries as hex strings.

The expressions are our fixed text, compiled once per op; they never contain user input.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from verify.targets.libs import (
    VENVS,
    Adapter,
    LibraryNotInstalled,
    env_version,
    in_env,
    install_hint,
    version,
)

__all__ = ["Library", "each_row"]


def each_row(call: str, *rows: str) -> str:
    """A batch expression calling the library once per row: ``rows`` name the rows of x0 (and
    x1, x2) inside ``call``. For tables that mix batched calls and calls on one point."""
    source = "x0" if len(rows) == 1 else f"zip({', '.join(f'x{i}' for i in range(len(rows)))})"
    return f"np.array([np.asarray({call}).ravel() for {', '.join(rows)} in {source}])"


@dataclass(frozen=True)
class Library:
    """A Python library measured through a table of expressions (see the module docstring).

    ``adapter``: the target it serves (its name, distribution and environment);
    ``label``: the library as messages name it (default the adapter's name);
    ``requirement``/``files``: its pins and envs/ files, for the install hint;
    ``imports``: the import lines, the snippet's header and what makes the expressions'
    namespace (``numpy as np`` is always there); ``expressions``: (group, op) -> source;
    ``convention``: the ``reference.conventions.Convention`` fields the library uses;
    ``check``: called before the imports run, raising ``LibraryNotInstalled`` where the
    environment cannot give the measured configuration (geomstats' backend variable).
    """

    adapter: Adapter
    requirement: str | tuple[str, ...]
    files: str
    imports: str
    expressions: Mapping[tuple[str, str], str]
    convention_fields: Mapping[str, str] = field(default_factory=dict)
    per_point: bool = False
    arguments: tuple[str, ...] = ()
    label: str = ""
    check: Callable[[], None] | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """The names the expressions give the op's inputs, first to last."""
        if self.arguments:
            return self.arguments
        return ("p", "v", "t") if self.per_point else ("x0", "x1", "x2")

    def convention(self):
        from reference.conventions import Convention

        return Convention(**self.convention_fields)

    def hint(self) -> str:
        a = self.adapter
        if a.env == "main":
            return install_hint(self.requirement, files=self.files)
        return install_hint(self.requirement, a.env, a.env_name or a.env, self.files)

    def namespace(self) -> dict:
        """The imports run in a fresh namespace: what the expressions see."""
        if self.check is not None:
            self.check()
        namespace: dict = {}
        source = f"import numpy as np\n{self.imports}\n"
        try:
            exec(compile(source, f"<{self.adapter.name} imports>", "exec"), namespace)
        except ImportError as exc:
            where = ("" if self.adapter.env == "main"
                     else f" in {VENVS / (self.adapter.env_name or self.adapter.env)}")
            raise LibraryNotInstalled(f"{self.label or self.adapter.name} is not importable"
                                      f"{where} ({exc}); {self.hint()}") from None
        return namespace

    def function(self, group: str, op: str, namespace: dict, size: int):
        """``group.op`` as a function of the input batches, giving the (n, size) output."""
        first, *rest = self.names
        parameters = ", ".join([first] + [f"{name}=None" for name in rest])
        code = compile(f"lambda {parameters}: {self.expressions[(group, op)]}",
                       f"<{self.adapter.name} {group}.{op}>", "eval")
        f = eval(code, namespace)  # our fixed expressions, never input
        np = namespace["np"]

        def batched(*inputs):
            xs = self._inputs(np, inputs)
            return np.asarray(f(*xs), dtype=np.float64).reshape(len(xs[0]), size)

        def per_point(*inputs):
            xs = self._inputs(np, inputs)
            out = np.empty((len(xs[0]), size), np.float64)
            for i, points in enumerate(zip(*xs)):
                out[i] = np.asarray(f(*points), dtype=np.float64).ravel()
            return out

        return per_point if self.per_point else batched

    def _inputs(self, np, inputs) -> list:
        if len(inputs) > len(self.names):
            raise ValueError(f"{self.adapter.name}: {len(inputs)} inputs, but the expressions "
                             f"name only {len(self.names)} ({', '.join(self.names)})")
        return [np.ascontiguousarray(x, dtype=np.float64) for x in inputs]

    def target(self):
        """The Target: outside the library's own environment, one naming that interpreter
        (the worker protocol runs this same factory there); inside it, the ops compiled."""
        from reference.ops import output_size
        from verify.targets.base import Target

        a = self.adapter
        convention = self.convention()
        if not in_env(a):
            python = a.python()
            env = VENVS / (a.env_name or a.env)
            if python is None:
                raise LibraryNotInstalled(f"{a.name} runs in its own environment {env}, which "
                                          f"does not exist: {self.hint()}")
            t = Target(a.name, env_version(a.distribution, a.env_name or a.env)
                       or "unknown", convention=convention, dtypes=("float64",),
                       description=a.description, python=python)
            for group, op in self.expressions:  # listed here, run there
                t.add(group, op, self._elsewhere)
            return t
        namespace = self.namespace()
        t = Target(a.name, version(a.distribution) or "unknown", convention=convention,
                   dtypes=("float64",), description=a.description)
        for group, op in self.expressions:
            size = output_size(group, op, convention)
            t.add(group, op, self.function(group, op, namespace, size))
        return t

    def _elsewhere(self, *inputs):
        a = self.adapter
        raise LibraryNotInstalled(f"{a.name} ops run in {VENVS / (a.env_name or a.env)} through "
                                  f"the worker protocol (WorkerClient.for_target({a.name!r})), "
                                  f"not here")

    def snippet(self, group: str, op: str, dtype: str, inputs_hex: list[list[str]]) -> str:
        """A stand-alone program computing ``group.op`` at one point as the adapter does.

        ``inputs_hex`` holds one list per input of the op, that input's entries as hex floats
        (our layout). The program prints one line: a JSON list of the output entries as hex
        strings. Where the library raises, so does the program. Run it in the adapter's
        environment."""
        name = self.adapter.name
        if (group, op) not in self.expressions:
            raise ValueError(f"{name} adapter does not offer {group}.{op}")
        if dtype != "float64":
            raise ValueError(f"{name} adapter computes in float64 only, not {dtype!r}")
        if len(inputs_hex) > len(self.names):
            raise ValueError(f"{name}: {len(inputs_hex)} inputs, but the expressions name only "
                             f"{len(self.names)} ({', '.join(self.names)})")
        lines = ["import json", "", "import numpy as np", self.imports, ""]
        for var, values in zip(self.names, inputs_hex):
            row = f"[float.fromhex(h) for h in {json.dumps(values)}]"
            lines.append(f"{var} = np.array({row if self.per_point else f'[{row}]'})")
        lines.append(f"out = {self.expressions[(group, op)]}")
        lines.append("print(json.dumps([float(v).hex() for v in "
                     "np.asarray(out, np.float64).ravel()]))")
        return "\n".join(lines) + "\n"
