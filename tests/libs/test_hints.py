"""Missing-library and missing-driver hints: a make target in a checkout, pip outside one."""

from __future__ import annotations

import re
import sys

import pytest

from verify import hints
from verify.drivers import Driver, DriverNotBuilt
from verify.targets.libs import VENVS, adapters


def test_in_a_checkout_the_hint_names_the_envs_file_and_the_make_target():
    assert hints.in_checkout()  # these tests run from the repository
    assert hints.install_hint("scipy==1.17.1", files="envs/main/scipy.txt") == \
        "install scipy==1.17.1 (envs/main/scipy.txt) with `make setup`"
    assert hints.install_hint(["sophuspy==1.2.0", "numpy==1.26.4"], "own", "sophuspy",
                              "envs/own/sophuspy.txt") == \
        ("install sophuspy==1.2.0, numpy==1.26.4 (envs/own/sophuspy.txt, .venvs/sophuspy) "
         "with `make setup`")
    assert hints.install_hint(["roma==1.8.0", "torch==2.5.1"], "torch", "torch").endswith(
        "with `make torch`")
    assert hints.driver_hint() == "run `make drivers`"


def test_outside_a_checkout_the_hint_is_a_pip_line_and_never_a_make_target():
    main = hints.install_hint("scipy==1.17.1", files="envs/main/scipy.txt", checkout=False)
    assert main == f"install it with `{sys.executable} -m pip install 'scipy==1.17.1'`"
    own = hints.install_hint(["sophuspy==1.2.0", "numpy==1.26.4"], "own", "sophuspy",
                             "envs/own/sophuspy.txt", checkout=False)
    assert f"python3 -m venv {VENVS / 'sophuspy'} && {VENVS / 'sophuspy'}/bin/python -m pip " \
           f"install 'sophuspy==1.2.0' 'numpy==1.26.4'" in own
    drivers = hints.driver_hint(checkout=False)
    for text in (main, own, drivers):
        assert not re.search(r"\bmake\b|\benvs/", text), text


@pytest.mark.parametrize("checkout", [True, False])
def test_every_adapter_words_its_hint_for_the_situation(monkeypatch, checkout):
    monkeypatch.setattr(hints, "in_checkout", lambda root=hints.ROOT: checkout)
    for name, adapter in adapters().items():
        if name == "pytorch3d":  # not on PyPI: its hint says how to build it
            continue
        text = adapter.install_hint()
        assert ("make " in text) == checkout, (name, text)
        assert ("pip install" in text) == (not checkout), (name, text)


def test_a_driver_not_built_says_how_to_build_it(monkeypatch, tmp_path):
    driver = Driver("nowhere", "C++", "no-such-binary")
    with pytest.raises(DriverNotBuilt, match="run `make drivers`"):
        driver.argv()
    monkeypatch.setattr(hints, "in_checkout", lambda root=hints.ROOT: False)
    with pytest.raises(DriverNotBuilt, match="built from the sources in lieverify's repository"):
        driver.argv()
