"""Every finding of the committed reports reproduces from its listed input.

For each finding of ``reports/report.json`` (and ``reports/torch/report.json`` when there is
one): the library's own snippet, run in the adapter's interpreter, prints exactly the recorded
output, bit for bit (or fails, for a crash or an exception); and the recorded input sent alone
to the target through the worker gives the recorded output again. Skipped, saying why, where
the library is not installed or the driver not built.
"""

import json
import math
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
POINTWISE = ("wrong answer", "non-principal", "NaN", "inf")


ALL = os.environ.get("LIEVERIFY_REPRODUCE_ALL") == "1"
"""Run every snippet (``make check-report``); by default the first finding of each target and
class of defect, so that ``make test`` stays within its time (every finding's input is still
sent alone through its target's worker)."""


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
                out.append(pytest.param(f, id=f"{rel}:F{i}:{f['target']}:{f['case']}:"
                                              f"{f['regime']}:{f['class']}"))
    if not out:
        out.append(pytest.param(None, marks=pytest.mark.skip(
            reason="no committed report with findings (reports/report.json); `make report` "
                   "makes it")))
    return out


def _findings_by_target():
    groups: dict[str, list] = {}
    for _path, data in _records():
        for f in data["findings"]:
            if f.get("reproducer", {}).get("input"):
                groups.setdefault(f["target"], []).append(f)
    if not groups:
        return [pytest.param(None, marks=pytest.mark.skip(
            reason="no committed report with findings (reports/report.json)"))]
    return [pytest.param(t, fs, id=t) for t, fs in sorted(groups.items())]


def _bits(values) -> list[str]:
    """Hex floats normalised (float.hex of the parsed value; any NaN as 'nan')."""
    out = []
    for v in values:
        x = float.fromhex(v) if isinstance(v, str) else float(v)
        out.append("nan" if math.isnan(x) else x.hex())
    return out


def _printed(stdout: str):
    line = [ln for ln in stdout.splitlines() if ln.strip()][-1]
    data = json.loads(line)
    if isinstance(data, dict):
        data = data.get("output", data.get("got"))
    return data


@pytest.mark.parametrize("f", _findings(every=ALL))
def test_snippet_prints_the_recorded_output(f):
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
    if f["class"] in POINTWISE:
        assert proc.returncode == 0, proc.stderr[-2000:]
        want = f["reproducer"].get("got_alone", f["reproducer"]["got"])
        assert _bits(_printed(proc.stdout)) == _bits(want)
    else:  # a crash or an exception: the library fails on this input alone
        assert proc.returncode != 0, proc.stdout[-2000:]


@pytest.mark.parametrize("target,findings", _findings_by_target())
def test_worker_gives_the_recorded_output_for_each_input_alone(target, findings):
    """Every finding of a target, its input sent alone through one worker."""
    from verify.errors import UserError
    from verify.worker.client import WorkerClient

    try:
        client = WorkerClient.for_target(target, timeout=60)
    except (UserError, RuntimeError, OSError) as exc:
        pytest.skip(f"{target} cannot be started here: {exc}")
    wrong = []
    with client:
        for f in findings:
            r = f["reproducer"]
            dt = np.dtype(f["dtype"])
            inputs = [np.array([[float.fromhex(h) for h in v]], dtype=np.float64).astype(dt)
                      for v in r["input"]]
            res = client.call(f["group"], f["op"], inputs, f["dtype"])
            if f["class"] in POINTWISE:
                want = r.get("got_alone", r["got"])  # batch_dependent: the batch gave r["got"]
                if not res.ok:
                    wrong.append(f"{f['case']} {f['regime']}: {res.kind}: {res.failure}")
                elif _bits([float(x).hex() for x in np.asarray(res.output, np.float64).ravel()]
                           ) != _bits(want):
                    wrong.append(f"{f['case']} {f['regime']}: output differs from the record")
            elif res.ok:
                wrong.append(f"{f['case']} {f['regime']}: recorded as {f['class']}, "
                             f"but the input alone succeeded")
    assert not wrong, "\n".join(wrong)
