import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """The `geardyn` binary: $GEARDYN_BIN (then required), else the checkout's release build."""
    env = os.environ.get("GEARDYN_BIN")
    path = pathlib.Path(env) if env else REPO / "target" / "release" / "geardyn"
    if not path.is_file():
        if env:
            pytest.fail(f"GEARDYN_BIN={env} is not a file")
        pytest.skip(f"no geardyn binary at {path} (build it with cargo build --release or set GEARDYN_BIN)")
    return str(path)
