"""Options shared by ``lieverify check``/``gate`` and the pytest plugin (one definition).

``add_run_options(add, prefix)`` calls ``add(name, **argparse_kwargs)`` for each option, so the
same definitions serve argparse (``parser.add_argument``) and pytest (``parser.addoption`` with
the ``--lieverify-`` prefix); ``add_selection_options`` (``--group``, ``--op``) and
``add_worker_options`` (``--python``, ``--timeout``) are the parts other commands share
(``lieverify conformance``), checked by ``validate_selection`` and ``validate_worker``.
``run_kwargs`` checks every name (``verify.verdict.names``: an unknown group, op, dtype, budget
or metric is a UserError with a did-you-mean) and asks the runner to refuse a group, op or
dtype the target does not offer (``strict``).
"""

from __future__ import annotations

from reference import ops
from verify.errors import UserError
from verify.verdict.budgets import BUDGETS
from verify.verdict.names import check_names

DTYPES = ("float64", "float32")


def add_run_options(add, prefix: str = "") -> None:
    p = f"--{prefix}"
    add(f"{p}budget", default="quick",
        help="how many points and how much worst-case search (every budget measures every "
             "operation the target offers): " + "; ".join(f"{b.name}: {b.description}"
                                                         for b in BUDGETS.values()))
    add_selection_options(add, prefix)
    add(f"{p}dtype", action="append", default=None,
        help="only these dtypes (repeatable; default: all the target supports)")
    add(f"{p}seed", type=int, default=0, help="sampling seed (default 0)")
    add(f"{p}n", type=int, default=None, help="points per case (default: the budget's)")
    add_worker_options(add, prefix)
    add(f"{p}cache-dir", default=None,
        help="reference cache directory (default $LIEVERIFY_CACHE_DIR or ~/.cache/lieverify)")
    add(f"{p}condition", action="store_true",
        help="compute the condition number κ at every point (by default it is computed at "
             "every point whose normwise error exceeds 2 eps, which is exact for the default "
             "'excess' metric at any bound ≥ 2)")
    add(f"{p}metric", default=None,
        help="the metric plain bounds apply to (default: the config's, else 'excess' = error / "
             "max(κ, 1); 'normwise' for strict bounds on the raw error)")
    add(f"{p}config", default=None,
        help="bounds file: a pyproject.toml with [tool.lieverify] or a lieverify.toml "
             "(default: found in the working directory)")


def add_selection_options(add, prefix: str = "") -> None:
    """``--group`` and ``--op`` (repeatable): which of the target's operations to run."""
    p = f"--{prefix}"
    add(f"{p}group", action="append", default=None,
        help=f"only these groups (repeatable; {', '.join(ops.GROUPS)}; default: every group "
             "the target offers)")
    add(f"{p}op", action="append", default=None, help="only these operations (repeatable)")


def add_worker_options(add, prefix: str = "") -> None:
    """``--python`` and ``--timeout``: how the target's worker runs."""
    p = f"--{prefix}"
    add(f"{p}python", default=None,
        help="run the target under this Python interpreter (another numpy, say)")
    add(f"{p}timeout", type=float, default=60.0, help="per-batch timeout in seconds")


def op_names() -> list[str]:
    return list(dict.fromkeys(o for _, o in ops.OPS))


def validate(values: dict, prefix: str = "--") -> None:
    """UserError naming the option for any unknown name or out-of-range number."""
    check_names(f"{prefix}budget", [values["budget"]], BUDGETS)
    validate_selection(values, prefix)
    check_names(f"{prefix}dtype", values.get("dtype"), DTYPES)
    if values.get("metric") is not None:
        from verify.metrics import PointErrors  # numpy: not needed to define the options

        check_names(f"{prefix}metric", [values["metric"]], PointErrors.METRICS)
    if values.get("n") is not None and values["n"] < 1:
        raise UserError(f"{prefix}n {values['n']}: points per case must be at least 1")
    validate_worker(values, prefix)


def validate_selection(values: dict, prefix: str = "--") -> None:
    """UserError (with a did-you-mean) for an unknown ``group`` or ``op`` name."""
    check_names(f"{prefix}group", values.get("group"), ops.GROUPS)
    check_names(f"{prefix}op", values.get("op"), op_names())


def validate_worker(values: dict, prefix: str = "--") -> None:
    """UserError for a ``timeout`` that is not a positive number of seconds."""
    if values.get("timeout") is not None and not values["timeout"] > 0:
        raise UserError(f"{prefix}timeout {values['timeout']}: must be a positive number of "
                        "seconds")


def run_kwargs(values: dict, prefix: str = "--") -> dict:
    """runner.run keyword arguments from parsed option values (argparse dest names)."""
    validate(values, prefix)
    return dict(budget=values["budget"], groups=values["group"], ops=values["op"],
                dtypes=values["dtype"], seed=values["seed"], n=values["n"],
                python=values["python"], timeout=values["timeout"],
                cache_dir=values["cache_dir"], full_condition=values["condition"], strict=True)
