"""Options shared by ``lieverify check``/``gate`` and the pytest plugin (one definition).

``add_run_options(add, prefix)`` calls ``add(name, **argparse_kwargs)`` for each option, so the
same definitions serve argparse (``parser.add_argument``) and pytest (``parser.addoption`` with
the ``--lieverify-`` prefix).
"""

from __future__ import annotations

from reference import ops
from verify.budgets import BUDGETS


def add_run_options(add, prefix: str = "") -> None:
    p = f"--{prefix}"
    add(f"{p}budget", default="quick", choices=list(BUDGETS),
        help="how much to look at: " + "; ".join(f"{b.name}: {b.description}"
                                                 for b in BUDGETS.values()))
    add(f"{p}group", action="append", choices=list(ops.GROUPS), default=None,
        help="only these groups (repeatable; default: the budget's)")
    add(f"{p}op", action="append", default=None, help="only these operations (repeatable)")
    add(f"{p}dtype", action="append", choices=["float64", "float32"], default=None,
        help="only these dtypes (repeatable; default: all the target supports)")
    add(f"{p}seed", type=int, default=0, help="sampling seed (default 0)")
    add(f"{p}n", type=int, default=None, help="points per case (default: the budget's)")
    add(f"{p}python", default=None,
        help="run the target under this Python interpreter (another numpy, say)")
    add(f"{p}timeout", type=float, default=60.0, help="per-batch timeout in seconds")
    add(f"{p}cache-dir", default=None,
        help="reference cache directory (default $LIEVERIFY_CACHE_DIR or ~/.cache/lieverify)")
    add(f"{p}condition", action="store_true",
        help="compute the condition number κ at every point, so bounds can use the 'excess' "
             "metric (error / κ: what the code adds beyond what conditioning forces)")
    add(f"{p}config", default=None,
        help="bounds file: a pyproject.toml with [tool.lieverify] or a lieverify.toml "
             "(default: found in the working directory)")


def run_kwargs(values: dict) -> dict:
    """runner.run keyword arguments from parsed option values (argparse dest names)."""
    return dict(budget=values["budget"], groups=values["group"], ops=values["op"],
                dtypes=values["dtype"], seed=values["seed"], n=values["n"],
                python=values["python"], timeout=values["timeout"],
                cache_dir=values["cache_dir"], full_condition=values["condition"])
