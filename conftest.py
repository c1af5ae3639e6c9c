"""Test-session set-up shared by the tests, the modules' doctests and the docs' examples."""

import pytest
from hypothesis import settings

# No deadline for an example: hypothesis's default fails an example that takes over 200 ms,
# a timing assert (this project has none), and an example fails on a machine busy with other work.
settings.register_profile("no-deadline", deadline=None)
settings.load_profile("no-deadline")


@pytest.fixture(scope="session", autouse=True)
def _result_cache(tmp_path_factory):
    """Point :mod:`verifier.cache` (and every ``verify`` a test starts) at a folder of the
    session's own, so that tests neither read what an earlier session left nor write into
    the user's ``~/.cache/verifier``."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VERIFIER_CACHE_DIR", str(tmp_path_factory.mktemp("verifier-cache")))
        yield
