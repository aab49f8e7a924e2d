"""Where the tests find the real data: ``WVS_TEST_DATA`` if set, else ``../shared/data`` beside the repository.

The real photographs (York Urban Database, CMU corridor frames) are not in the repository. Without them the
tests that read them are reported as skipped with one line saying where the data comes from; with
``WVS_REQUIRE_DATA=1`` (what ``.ci/run`` sets) a missing folder fails them instead, so CI never skips them.
"""
import os
from pathlib import Path

import pytest

DATA = Path(os.environ.get("WVS_TEST_DATA") or Path(__file__).resolve().parents[1].parent / "shared" / "data")


def require(path: Path) -> Path:
    """``path`` (under DATA) if it exists; else skip (or fail with WVS_REQUIRE_DATA=1) saying where to get it."""
    path = Path(path)
    if path.exists():
        return path
    message = (f"real data not found: {path} (the York Urban / CMU corridor photographs with ground truth; "
               f"set WVS_TEST_DATA to the folder holding yud-indoor/, yud-more/ and cmu-corridor/)")
    if os.environ.get("WVS_REQUIRE_DATA") == "1":
        pytest.fail(message)
    pytest.skip(message)


def shared_data(sub: str) -> Path:
    """A data set folder with its ground_truth.json."""
    d = DATA / sub
    require(d / "ground_truth.json")
    return d
