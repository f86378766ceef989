"""The HTML page in a real browser: headless Chromium loads the small report's page (offline,
from a file URL), runs its script without an error, shows the leaderboard as a colour matrix
whose cells link to defects, and hides what the filters in the address leave out.

Debian's ``chromium`` is installed by the set-up where it is missing (as root, with apt-get,
non-interactive); where it cannot be, the tests are skipped with the reason."""

import os
import re
import shutil
import subprocess
import time

import pytest

INSTALL_TIMEOUT = 900


def _install() -> str | None:
    """The browser's path, installing it where missing; None and a reason where it cannot."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    if os.name != "posix" or os.geteuid() != 0:
        pytest.skip("chromium is not installed and installing it needs root")
    if not shutil.which("apt-get"):
        pytest.skip("chromium is not installed and there is no apt-get to install it")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    cmd = ["apt-get", "install", "-y", "--no-install-recommends", "chromium"]
    t0 = time.monotonic()
    done = None
    for attempt in (cmd, ["apt-get", "update"], cmd):
        try:
            done = subprocess.run(attempt, env=env, capture_output=True, text=True,
                                  timeout=INSTALL_TIMEOUT)
        except subprocess.TimeoutExpired:
            pytest.skip(f"installing chromium took over {INSTALL_TIMEOUT} s")
        if attempt is cmd and done.returncode == 0:
            break
    path = shutil.which("chromium")
    if not path:
        tail = (done.stderr or done.stdout or "").strip().splitlines()[-1:] if done else []
        pytest.skip("chromium could not be installed with apt-get: " + " ".join(tail))
    print(f"chromium installed in {time.monotonic() - t0:.1f} s")
    return path


@pytest.fixture(scope="module")
def chromium():
    return _install()


def _run(browser, url, *extra, timeout=120):
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
           "--no-first-run", "--disable-extensions", "--enable-logging=stderr", "--v=0",
           "--virtual-time-budget=3000", *extra, url]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr[-2000:]
    return done


def _console_errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines()
            if "CONSOLE" in line and ("Uncaught" in line or "Error" in line)]


def _dom(browser, page, fragment=""):
    done = _run(browser, page.as_uri() + fragment, "--dump-dom")
    assert not _console_errors(done.stderr), _console_errors(done.stderr)
    dom = done.stdout
    assert 'data-ready="1"' in dom, "the page's script did not finish"
    errors = re.search(r'<div id="js-errors"[^>]*>(.*?)</div>', dom, flags=re.S)
    assert errors is not None and errors.group(1).strip() == "", errors.group(1)
    return dom


def _hidden(dom: str, tag: str, attr: str) -> dict[str, set[bool]]:
    """value of ``attr`` → {hidden?} over the ``tag`` elements carrying it."""
    out: dict[str, set[bool]] = {}
    for m in re.finditer(rf"<{tag}\b([^>]*)>", dom):
        attrs = m.group(1)
        v = re.search(rf'data-{attr}="([^"]*)"', attrs)
        if v:
            hid = bool(re.search(r'class="[^"]*\bhidden\b', attrs))
            out.setdefault(v.group(1), set()).add(hid)
    return out


def test_page_renders_without_errors(chromium, small_report, tmp_path):
    out, written = small_report
    page = out / "report.html"
    t0 = time.monotonic()
    dom = _dom(chromium, page)
    # the leaderboard: coloured cells, numbers linking to defects, collapsible defects
    assert re.search(r'<td class="r lb-(c4|c1e3|c1e8|worse|fail)"', dom)
    assert re.search(r'class="r lb-(worse|fail|c1e8|c1e3)"[^>]*><a href="#', dom)
    assert "<details><summary>" in dom
    # nothing hidden without a filter
    assert not any(True in v for v in _hidden(dom, "tr", "lib").values())
    shot = tmp_path / "report.png"
    _run(chromium, page.as_uri(), f"--screenshot={shot}", "--window-size=1400,1800")
    assert shot.read_bytes()[:4] == b"\x89PNG" and shot.stat().st_size > 10_000
    print(f"rendered and screenshot in {time.monotonic() - t0:.1f} s: {shot}")


def test_filters_from_the_address_hide_the_rest(chromium, small_report):
    out, written = small_report
    page = out / "report.html"
    lib = next(t["name"] for t in written.record["targets"]
               if t["status"] == "measured" and t["name"] != "exemplary")
    dom = _dom(chromium, page, f"#lib={lib}")
    assert f'data-filtered="lib={lib}"' in dom
    rows = _hidden(dom, "tr", "lib")
    assert rows[lib] == {False}
    assert all(v == {True} for k, v in rows.items() if k != lib)
    # a leaderboard table none of whose rows is left goes whole
    assert all(("hidden" in m.group(1)) == (lib not in m.group(2))
               for m in re.finditer(r"<table([^>]*)>(.*?)</table>", dom, flags=re.S)
               if 'data-lib="' in m.group(2) and "lb-" in m.group(2))
    sections = _hidden(dom, "section", "lib")
    assert sections[lib] == {False} and all(v == {True} for k, v in sections.items()
                                            if k != lib)
    # by group and operation: the leaderboard's other columns go
    dom = _dom(chromium, page, "#group=SO3&op=SO3.log")
    cols = _hidden(dom, "th", "op")
    assert cols["SO3.log"] == {False}
    assert cols.get("SO3.exp") == {True} and all(v == {True} for k, v in cols.items()
                                                 if k != "SO3.log")
    assert _hidden(dom, "div", "group").get("S3") == {True}
    # by group alone: a cell or column with an op and no group is of its op's group
    dom = _dom(chromium, page, "#group=SO3")
    cols = _hidden(dom, "th", "op")
    assert cols["SO3.log"] == {False} and cols["SO3.exp"] == {False}
    assert all(v == {True} for k, v in cols.items() if not k.startswith("SO3."))
    assert any(not k.startswith("SO3.") for k in cols)
