"""The pytest plugin: a library's own pytest run gates its target."""


pytest_plugins = ["pytester"]


def _write_target(pytester, name="mylib_target.py"):
    pytester.makepyfile(**{name[:-3]: (
        "from verify.targets import BUILTIN_TARGETS\n"
        "careful = BUILTIN_TARGETS['careful']\n"
        "acos = BUILTIN_TARGETS['bad-log-acos']\n"
    )})


def test_generated_items_pass_and_fail_per_regime(pytester, cache):
    _write_target(pytester)
    common = ["--lieverify-group", "SO3", "--lieverify-op", "log", "--lieverify-dtype",
              "float64", "--lieverify-cache-dir", str(cache), "-p", "no:cacheprovider"]
    ok = pytester.runpytest_subprocess("--lieverify", "mylib_target.py:careful", *common)
    outcomes = ok.parseoutcomes()
    assert ok.ret == 0 and outcomes["passed"] >= 5 and "failed" not in outcomes
    bad = pytester.runpytest_subprocess("--lieverify", "mylib_target.py:acos", *common)
    assert bad.ret == 1
    bad.stdout.fnmatch_lines(["*SO3.log.float64.tiny: excess max*> bound*argmax input 0x*"])


def test_fixture_fails_with_the_gate_messages(pytester, cache):
    _write_target(pytester)
    pytester.makepyfile(test_lie=(
        "def test_careful(lieverify_gate):\n"
        f"    lieverify_gate('mylib_target.py:careful', group=['SO3'], op=['exp'],"
        f" dtype=['float64'], cache_dir={str(cache)!r})\n"
        "def test_acos(lieverify_gate):\n"
        f"    lieverify_gate('mylib_target.py:acos', group=['SO3'], op=['log'],"
        f" dtype=['float64'], cache_dir={str(cache)!r})\n"
    ))
    res = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    res.assert_outcomes(passed=1, failed=1)
    res.stdout.fnmatch_lines(["*SO3.log.float64.small*"])


def test_bad_usage_is_a_usage_error(pytester, cache):
    """An op typo or a group the target does not offer never passes on nothing."""
    _write_target(pytester)
    res = pytester.runpytest_subprocess("--lieverify", "mylib_target.py:careful",
                                        "--lieverify-op", "expp", "--lieverify-cache-dir",
                                        str(cache), "-p", "no:cacheprovider")
    assert res.ret == 4  # pytest's usage error
    res.stderr.fnmatch_lines(["*--lieverify-op 'expp' is not known; did you mean 'exp'*"])
    res = pytester.runpytest_subprocess("--lieverify", "mylib_target.py:careful",
                                        "--lieverify-group", "SO2", "--lieverify-cache-dir",
                                        str(cache), "-p", "no:cacheprovider")
    assert res.ret == 4
    res.stderr.fnmatch_lines(["*does not offer SO2*"])
