import pytest

from verify import truth as tr

USER_DEFAULT_CACHE_DIR = tr.default_cache_dir


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    """Every test gets its own reference cache: none reads or fills the user's. (Only the
    truth cache moves: ``$LIEVERIFY_CACHE_DIR`` also holds the symbolic layer's derivations,
    which stay shared so that tests do not re-derive them.)"""
    monkeypatch.setattr(tr, "default_cache_dir", lambda: tmp_path / "cache")
    return tmp_path / "cache"


@pytest.fixture
def user_default_cache_dir():
    """``verify.truth.default_cache_dir`` itself (``_private_cache`` replaces it in every test).
    A fixture, not ``from conftest import``: with several conftest.py files in the run, the
    module named ``conftest`` is whichever was imported last."""
    return USER_DEFAULT_CACHE_DIR


@pytest.fixture(scope="session")
def pool():
    """One process pool for the session: its workers set the reference up once, not per test."""
    with tr.process_pool(2) as p:
        yield p
