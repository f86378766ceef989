import pytest


@pytest.fixture(scope="session")
def cache(tmp_path_factory):
    """One reference cache for the harness tests (cold at the start of every run)."""
    return tmp_path_factory.mktemp("reference-cache")
