"""pytest plugin (``pytest11`` entry point ``lieverify``): a library gates itself in its own run.

Two ways in:

* ``pytest --lieverify mylib_target.py:target [--lieverify-budget quick …]`` adds one test per
  gate check (case × regime) to the session; each fails with the gate's message.
* The ``lieverify_gate`` fixture, for a test of your own::

      def test_lie_accuracy(lieverify_gate):
          lieverify_gate("mylib_target.py:target", groups=["SO3"])   # fails with the messages

The options are the same definitions as ``lieverify gate``'s (``verify.verdict.options``) and
the verdict is the gate's (``verify.verdict.decide``); bad usage (an unknown or not offered
group, op or dtype, a bound pattern matching nothing, nothing measured) is a pytest usage error.
Nothing heavy is imported unless the plugin is used.
"""

from __future__ import annotations

import pytest

from verify.verdict.options import add_run_options, run_kwargs

PREFIX = "lieverify-"


def pytest_addoption(parser) -> None:
    group = parser.getgroup("lieverify", "Lie-group accuracy gate (lieverify)")
    group.addoption("--lieverify", action="append", default=[], metavar="TARGET",
                    help="gate this target (built-in name, module:object or file.py:object); "
                         "repeatable")

    def add(name, **kw):
        group.addoption(name, dest=name[2:].replace("-", "_"), **kw)

    add_run_options(add, prefix=PREFIX)


def _values(config) -> dict:
    names = ("budget", "group", "op", "dtype", "seed", "n", "python", "timeout", "cache_dir",
             "condition", "metric", "config")
    return {k: config.getoption(f"lieverify_{k}") for k in names}


class GateFailure(Exception):
    pass


class GateItem(pytest.Item):
    def __init__(self, *, check, **kwargs):
        super().__init__(**kwargs)
        self.check = check

    def runtest(self) -> None:
        if not self.check.passed:
            raise GateFailure(self.check.message)

    def repr_failure(self, excinfo, style=None):
        if isinstance(excinfo.value, GateFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self):
        return self.path, None, f"lieverify {self.name}"


def _judge(target: str, values: dict, **options):
    from verify import runner, verdict
    from verify.errors import UserError

    try:
        kw = run_kwargs(values, prefix=f"--{PREFIX}") | options
        b = verdict.load(values.get("config")).with_metric(values.get("metric"))
        run_ = runner.run(target, progress=False, **kw)
        baseline = verdict.load_baseline(b.baseline) if b.baseline else None
        return verdict.decide(run_, b, baseline)
    except UserError as exc:
        raise pytest.UsageError(f"lieverify {target}: {exc}") from None


def pytest_collection_modifyitems(session, config, items) -> None:
    targets = config.getoption("lieverify")
    if not targets:
        return
    values = _values(config)
    for target in targets:
        verdict = _judge(target, values)
        for check in verdict.checks:
            if check.kind == "skipped":
                continue
            name = (f"{target}::{check.case}[{check.regime}]::{check.kind}"
                    + (f"[{check.metric}]" if check.metric else ""))
            items.append(GateItem.from_parent(session, name=name, check=check))


@pytest.fixture
def lieverify_gate(request):
    """Call with a target and ``runner.run`` options; fails the test with every failed check."""
    defaults = _values(request.config)

    def gate_(target: str, **options):
        values = {**defaults, **{k: options.pop(k) for k in list(options) if k in defaults}}
        verdict = _judge(target, values, **options)
        if not verdict.passed:
            pytest.fail("\n".join(c.message for c in verdict.failures), pytrace=False)
        return verdict

    return gate_
