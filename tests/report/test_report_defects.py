"""The pages from a record with diagnosed defects (schema 2), and from one without (each
(target, group.op) with findings is one entry); rendered from a small record built here."""

import re

from verify.report import build, leaderboard, pages, ranked


def _regime(name, excess, normwise=None, failures=0):
    nw = excess if normwise is None else normwise
    return {"regime": name, "count": 10, "failures": failures,
            "failure_reasons": {"nan": failures} if failures else {}, "uncertified": 0,
            "non_principal": 0, "branch_cut": 0, "sign_flips": 0,
            "normwise": {"max": nw, "p99": nw, "rms": nw}, "componentwise_max": nw,
            "geodesic_max": nw, "defect_max": 0.0, "excess_max": excess,
            "past_threshold": nw > 4, "forced_by_conditioning": nw > 4 and excess <= 4,
            "worst": {"input": [["0x1.0p+0"]], "condition": 1.0, "error_eps": nw}}


def _entry(target, group, op, regimes, dtype="float64", status="measured"):
    return {"target": target, "case": f"{group}.{op}.{dtype}", "group": group, "op": op,
            "dtype": dtype, "status": status, "count": 10, "regimes": regimes,
            **({"reason": "not offered"} if status == "skipped" else {})}


def _finding(target, group, op, regime, excess, cls="wrong answer", defect=None):
    f = {"target": target, "kind": "library", "role": "library",
         "case": f"{group}.{op}.float64", "group": group, "op": op, "dtype": "float64",
         "command": f"lieverify check {target}", "regime": regime, "class": cls,
         "points": 3, "of": 10, "max_eps": excess, "excess_max": excess,
         "reproducer": {"input": [["0x1.0p-30"]], "expected": ["0x1.0p+0"],
                        "got": ["0x1.1p+0"], "error_eps": excess,
                        "relative_error": 1e-3, "componentwise_ulps": 5.0}}
    if defect:
        f["defect"] = defect
    return f


def _target(name, role="library"):
    return {"name": name, "kind": "library" if role == "library" else "exemplary",
            "role": role, "status": "measured", "version": "1",
            "convention": {"tangent_order": "phi_rho"}, "dtypes": ["float64"],
            "environment": {}, "cases": {"measured": 2, "failed": 0, "skipped": 1}}


def record(with_defects=True):
    rec = {
        "schema_version": 2 if with_defects else 1,
        "generator": {"command": "lieverify report (test)", "version": "0"},
        "settings": {"suite": "default", "budget": "quick", "budget_description": "test",
                     "seed": 0, "restrictions": {}, "threshold_eps": 4,
                     "reference": {"version": "0", "backend": "arb"}},
        "targets": [_target("exemplary", "floor"), _target("libA"), _target("libB")],
        "accuracy": [
            _entry("exemplary", "SO3", "exp", [_regime("small", 1.5, 3e15)]),
            _entry("exemplary", "SO3", "log", [_regime("small", 1.0)]),
            _entry("libA", "SO3", "exp", [_regime("small", 2.0)]),
            _entry("libA", "SO3", "log", [_regime("small", 5e5), _regime("near_pi", 3e9)]),
            _entry("libA", "SE3", "jl", [], status="skipped"),
            _entry("libB", "SO3", "exp", [_regime("small", 200.0)]),
            _entry("libB", "SO3", "log", [_regime("medium", 1.0, failures=2)]),
        ],
        "findings": [
            _finding("libA", "SO3", "log", "small", 5e5,
                     defect="libA-1" if with_defects else None),
            _finding("libA", "SO3", "log", "near_pi", 3e9,
                     defect="libA-2" if with_defects else None),
            _finding("libB", "SO3", "exp", "small", 200.0,
                     defect="libB-1" if with_defects else None),
            _finding("libB", "SO3", "log", "medium", None, cls="NaN",
                     defect="libB-2" if with_defects else None),
        ],
        "claims": None,
    }
    if with_defects:
        def defect(i, target, title, diagnosis, findings, rank, excess, onset, fix):
            return {"id": i, "target": target, "title": title, "diagnosis": diagnosis,
                    "evidence": "slope 1 in log-log below the onset",
                    "cases": sorted({f"{rec['findings'][k]['case']}" for k in findings}),
                    "regimes": sorted({rec["findings"][k]["regime"] for k in findings}),
                    "findings": findings, "onset": onset,
                    "scaling": {"kind": "1/θ", "slope": -1.0},
                    "fix": {"text": fix, "exemplary_error_eps": 1.2},
                    "severity": {"rank": rank, "score": 10.0 - rank, "excess_max": excess,
                                 "coverage": 0.3},
                    "reproducer": rec["findings"][findings[0]]["reproducer"],
                    "snippet": "print(1)", "issue_file": f"issues/{i}.md"}
        rec["defects"] = [
            defect("libA-2", "libA", "Log loses π", "division by sin θ near π", [1], 1, 3e9,
                   {"theta": 3.0, "side": "above", "theta_high": None, "text": ""},
                   "use atan2"),
            defect("libA-1", "libA", "Log cancels at small θ", "catastrophic cancellation",
                   [0], 3, 5e5, {"theta": 1e-4, "side": "below", "theta_high": None,
                                 "text": "θ < 1e-4"}, "Taylor series below 1e-4"),
            defect("libB-2", "libB", "NaN at medium θ", "acos/asin near ±1", [3], 2, None,
                   {"theta": None, "side": None, "theta_high": None, "text": ""}, "clamp"),
            defect("libB-1", "libB", "exp switches too late", "switch too late", [2], 4,
                   200.0, {"theta": 1e-3, "side": "between", "theta_high": 1e-2,
                           "text": ""}, "switch at 1e-5"),
        ]
    return rec


def test_leaderboard_classes_and_worst_excess():
    rows, cols, cells = leaderboard.matrix(record())
    assert rows == ["exemplary", "libA", "libB"]
    assert cols == [("SO3", "exp"), ("SO3", "log")]  # SE3.jl: not offered by anyone
    assert cells[("libA", "SO3", "exp")].klass == "c4"
    assert cells[("libA", "SO3", "log")].klass == "worse"  # 3e9: the worse regime
    assert cells[("libB", "SO3", "exp")].klass == "c1e3"
    assert cells[("libB", "SO3", "log")].klass == "fail"
    # the floor reads its excess, not the raw error that conditioning forces (3e15)
    assert leaderboard.worst_excess(record())["exemplary"] == 1.5


def test_pages_render_the_record_defects(tmp_path):
    texts = build.render(record(), base=tmp_path, claims_link="seed-claims.md")
    md = texts["report.md"]
    # ranked by severity: libA-2 (rank 1), libB-2, libA-1, libB-1
    order = [m for m in re.findall(r"^#### (\S+)$", md, flags=re.M)]
    assert order == ["libA-2", "libB-2", "libA-1", "libB-1"]
    assert "division by sin θ near π" in md and "fix: use atan2" in md
    assert "onset: θ > 3" in md and "onset: θ < 1e-4" in md and "onset: 1.00e-3 < θ < 0.01" in md
    # a measured defect's bug report is written beside the pages: linked, whatever the folder
    # held before (a page must not depend on an earlier run)
    assert "[issue](issues/libA-2.md)" in md and "[issue](issues/libA-1.md)" in md
    # the leaderboard cell of libA's Log links to both its defects, rank first
    assert "[3.0e9](#liba-2) [+](#liba-1)" in md
    assert "🟥" in md and "✗" in md and "🟨" in md
    # the summary reads the worst excess: the floor is 1.5, not 3e15
    row = next(line for line in md.splitlines() if line.startswith("| [`exemplary`]")
               and "floor" in line and "| 1.5 |" in line)
    assert "3.00e15" in row
    lib = texts["libs/libA.md"]
    assert "## Defects" in lib and "### libA-2" in lib and "scaling: 1/θ, slope -1" in lib
    assert "[libA-1](libA.md#liba-1)" in lib  # a finding links its defect
    page = texts["report.html"]
    assert 'id="liba-2"' in page and 'id="lib-libA-liba-2"' in page
    assert '<details><summary>libA-2: Log loses π' in page
    ids = re.findall(r' id="([^"]+)"', page)
    assert len(ids) == len(set(ids))
    for frag in re.findall(r'href="#([^"]+)"', page):
        assert frag in ids, frag


def test_without_defects_each_target_op_is_one_entry(tmp_path):
    rec = record(with_defects=False)
    ds = ranked.of(rec)
    assert [x["id"] for x in ds] == ["libB-2", "libA-1", "libB-1"]  # NaN first, then 3e9, 200
    assert ds[1]["findings"] == [0, 1] and ds[1]["severity"]["excess_max"] == 3e9
    assert ds[0]["severity"]["failing"] and ds[0]["severity"]["excess_max"] is None
    texts = build.render(rec, base=tmp_path, claims_link="seed-claims.md")
    assert "This record has no diagnosed defects" in texts["report.md"]
    assert "[3.0e9](#liba-1)" in texts["report.md"]
    assert set(texts) == {"report.md", "report.html", "libs/exemplary.md", "libs/libA.md",
                          "libs/libB.md"}
    assert pages.slug("tests/x/file.py:picky") == "file.py-picky"


def test_torch_report_is_linked_where_it_exists(tmp_path):
    assert "torch/report.md" not in build.render(record(), base=tmp_path)["report.md"]
    (tmp_path / "torch").mkdir()
    (tmp_path / "torch" / "report.md").write_text("# torch\n")
    texts = build.render(record(), base=tmp_path)
    assert "[torch/report.md](torch/report.md)" in texts["report.md"]
    assert 'href="torch/report.md"' in texts["report.html"]
    (tmp_path / "torch" / "report.html").write_text("<!DOCTYPE html>\n")
    assert 'href="torch/report.html"' in build.render(record(), base=tmp_path)["report.html"]


def test_library_figure_marks_defect_onsets():
    """The small multiples draw from per-point series (here made up) and mark onsets."""
    import numpy as np

    from verify.report import plots

    theta = np.geomspace(1e-20, 3.0, 400)
    err = np.where(theta < 1e-4, 1e-4 / theta, 0.5)
    s = {"theta": theta, "err": np.clip(err, plots.Y_FLOOR, plots.Y_CEILING),
         "good": np.ones(400, bool), "bad": theta > 2.9, "other": np.zeros(400, bool),
         "near_pi": np.zeros(400, bool), "pi_offset": np.abs(theta - np.pi)}
    floor = {**s, "err": np.full(400, 0.5)}
    fig = plots.library_figure("libA", [("SO3.log", {"float64": plots.thin(s)},
                                          {"float64": floor}, [1e-4]),
                                         ("SO3.exp", {"float64": s}, {}, [])])
    onset_lines = [ln for ln in fig.axes[0].get_lines() if ln.get_linestyle() == ":"]
    assert [ln.get_xdata()[0] for ln in onset_lines] == [1e-4]
    data = plots.png(fig, dpi=plots.SMALL_DPI, palette=plots.SMALL_PALETTE)
    assert data[:4] == b"\x89PNG" and len(data) < 40_000
