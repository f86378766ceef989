"""Every finding of the committed reports reproduces from its listed input.

For each finding of ``reports/report.json`` (and ``reports/torch/report.json`` when there is
one): the library's own snippet, run in the adapter's interpreter, prints the recorded output
(or fails, for a crash or an exception); and the recorded input sent alone to the target through
the worker gives the recorded output again. Bit for bit where the target runs with the record's
dispatch signature and version (``verify.dispatch``); elsewhere the finding must reproduce
within ``verify.reproduce.FACTOR`` (the same class, the error within the factor), and the
terminal summary says how many did which. Skipped, saying why, where the library is not
installed or the driver not built.
"""

import functools
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
RECORDS = [Path(p) for p in os.environ.get("LIEVERIFY_REPORT_RECORDS", "").split(os.pathsep)
           if p] or [ROOT / "reports" / "report.json", ROOT / "reports" / "torch" / "report.json"]
"""The records checked; ``LIEVERIFY_REPORT_RECORDS`` (paths separated by ``os.pathsep``) checks
others, such as a freshly made report before it is committed."""

ALL = os.environ.get("LIEVERIFY_REPRODUCE_ALL") == "1"
"""Run every snippet (``make check-report``); by default the first finding of each target and
class of defect, so that ``make test`` stays within its time (every finding's input is still
sent alone through its target's worker)."""


@functools.cache
def _records():
    out = []
    for path in RECORDS:
        if path.is_file():
            out.append((path, json.loads(path.read_text(encoding="utf-8"))))
    return out


def _findings(every: bool = True):
    out = []
    seen = set()
    for path, data in _records():
        for i, f in enumerate(data["findings"], 1):
            key = (path, f["target"], f["class"])
            if not every and key in seen:
                continue
            seen.add(key)
            if f.get("reproducer", {}).get("input"):
                rel = path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) \
                    else str(path)
                out.append(pytest.param({**f, "_record": path},
                                        id=f"{rel}:F{i}:{f['target']}:{f['case']}:"
                                           f"{f['regime']}:{f['class']}"))
    if not out:
        out.append(pytest.param(None, marks=pytest.mark.skip(
            reason="no committed report with findings (reports/report.json); `make report` "
                   "makes it")))
    return out


def _findings_by_target():
    groups: dict[str, list] = {}
    for path, data in _records():
        for f in data["findings"]:
            if f.get("reproducer", {}).get("input"):
                groups.setdefault(f["target"], []).append({**f, "_record": path})
    if not groups:
        return [pytest.param(None, marks=pytest.mark.skip(
            reason="no committed report with findings (reports/report.json)"))]
    return [pytest.param(t, fs, id=t) for t, fs in sorted(groups.items())]


def _target_entry(record_path: Path, target: str) -> dict:
    for path, data in _records():
        if path == record_path:
            for t in data["targets"]:
                if t["name"] == target:
                    return t
    return {}


def _exact(entry: dict, dispatch_now: dict, version_now) -> bool:
    """The record was made with this dispatch signature and target version."""
    from verify import dispatch

    return (dispatch.same((entry.get("environment") or {}).get("dispatch"), dispatch_now)
            and entry.get("version") == version_now)


@functools.cache
def _worker_here(target: str):
    """(dispatch signature, version) of ``target``'s worker here, or the reason it cannot run."""
    from verify.errors import UserError
    from verify.worker.client import WorkerClient

    try:
        with WorkerClient.for_target(target, timeout=60) as client:
            return client.worker["dispatch"], client.info.version
    except (UserError, RuntimeError, OSError) as exc:
        return str(exc)


def _printed(stdout: str):
    line = [ln for ln in stdout.splitlines() if ln.strip()][-1]
    data = json.loads(line)
    if isinstance(data, dict):
        data = data.get("output", data.get("got"))
    return data


def _record(request, outcomes) -> None:
    request.node.user_properties.append(("reproduced", [o.how for o in outcomes]))


@pytest.mark.dispatch
@pytest.mark.parametrize("f", _findings(every=ALL))
def test_snippet_prints_the_recorded_output(f, request):
    from verify import reproduce

    sn = f.get("snippet") or {}
    if not sn.get("source") or "python" not in sn:
        why = sn.get("error") or "not a Python library; see the worker check"
        pytest.skip(f"{f['target']}: no Python snippet ({why})")
    python = ROOT / sn["python"]
    if not python.exists():
        pytest.skip(f"{f['target']}: {sn['python']} does not exist (library not installed)")
    proc = subprocess.run([str(python), "-c", sn["source"]], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)
    if "ModuleNotFoundError" in proc.stderr:
        pytest.skip(f"{f['target']}: not installed in {sn['python']}: "
                    f"{proc.stderr.strip().splitlines()[-1]}")
    here = _worker_here(f["target"])
    if isinstance(here, str):
        pytest.skip(f"{f['target']} cannot be started here: {here}")
    entry = _target_entry(f["_record"], f["target"])
    ok = proc.returncode == 0
    output = _printed(proc.stdout) if ok and f["class"] in reproduce.POINTWISE else None
    if output is not None:
        output = [float.fromhex(v) if isinstance(v, str) else float(v) for v in output]
    outcome = reproduce.judge_output(
        f, ok=ok, output=output, failure=proc.stderr[-2000:], exact=_exact(entry, *here),
        convention=entry.get("convention"))
    _record(request, [outcome])
    assert outcome.ok, f"{f['case']} {f['regime']}: {outcome.message}"


@pytest.mark.dispatch
@pytest.mark.parametrize("target,findings", _findings_by_target())
def test_worker_gives_the_recorded_output_for_each_input_alone(target, findings, request):
    """Every finding of a target, its input sent alone through one worker."""
    from verify import reproduce
    from verify.errors import UserError
    from verify.worker.client import WorkerClient

    try:
        client = WorkerClient.for_target(target, timeout=60)
    except (UserError, RuntimeError, OSError) as exc:
        pytest.skip(f"{target} cannot be started here: {exc}")
    wrong, outcomes = [], []
    with client:
        for f in findings:
            entry = _target_entry(f["_record"], target)
            exact = _exact(entry, client.worker["dispatch"], client.info.version)
            r = f["reproducer"]
            dt = np.dtype(f["dtype"])
            inputs = [np.array([[float.fromhex(h) for h in v]], dtype=np.float64).astype(dt)
                      for v in r["input"]]
            res = client.call(f["group"], f["op"], inputs, f["dtype"])
            o = reproduce.judge_output(f, ok=res.ok, output=res.output if res.ok else None,
                                       failure=f"{res.kind}: {res.failure}", exact=exact,
                                       convention=entry.get("convention"))
            outcomes.append(o)
            if not o.ok:
                wrong.append(f"{f['case']} {f['regime']} ({f['class']}): {o.message}")
    _record(request, outcomes)
    assert not wrong, "\n".join(wrong)
