"""Session checks shared by every package's tests.

``SPARSETRAV_REQUIRE_WARP=1`` (set by ``make test`` and ``make test-warp``): where the
``warp`` extra of sparsetrav-core installs mujoco-warp (its platform marker is true
here), ``import mujoco_warp`` must work, so the warp tests run instead of skipping.
Without the variable, or on a platform warp-lang has no wheel for, they skip with a
reason (``pytest -rs`` lists it).
"""

from __future__ import annotations

import os
from importlib.metadata import PackageNotFoundError, requires

import pytest
from packaging.requirements import Requirement


def _warp_expected() -> bool:
    """True when ``sparsetrav-core[warp]`` installs mujoco-warp on this platform."""
    try:
        texts = requires("sparsetrav-core") or []
    except PackageNotFoundError:
        return False
    for text in texts:
        req = Requirement(text)
        if req.name == "mujoco-warp":
            return req.marker is None or req.marker.evaluate({"extra": "warp"})
    return False


def pytest_sessionstart(session: pytest.Session) -> None:
    if os.environ.get("SPARSETRAV_REQUIRE_WARP") != "1" or not _warp_expected():
        return
    try:
        import mujoco_warp  # noqa: F401
    except Exception as exc:
        raise pytest.UsageError(
            "SPARSETRAV_REQUIRE_WARP=1: the warp extra installs mujoco-warp on this platform, "
            f"but `import mujoco_warp` failed ({type(exc).__name__}: {exc}); run "
            "`pip install -e 'packages/core[warp]'` (`make test` installs it from "
            "requirements.lock)") from exc
