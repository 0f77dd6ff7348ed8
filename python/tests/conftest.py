"""Shared fixtures: the repository root, the CLI binary, and the CLI's run of a file."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def cli_binary() -> Path:
    """The `frfsweep` binary of this checkout's release build (FRFSWEEP_BIN overrides)."""
    if os.environ.get("FRFSWEEP_BIN"):
        return Path(os.environ["FRFSWEEP_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    return target / "release" / "frfsweep"


@pytest.fixture(scope="session")
def frfsweep_cli():
    b = cli_binary()
    if not b.exists():
        pytest.fail(
            f"{b} does not exist: build it with `cargo build --release` (or set FRFSWEEP_BIN)"
        )
    return b


@pytest.fixture(scope="session")
def cli_run(tmp_path_factory, frfsweep_cli):
    """Runs `frfsweep run FILE --out DIR --engine cpu --quiet` and returns DIR."""
    cache = {}

    def run(file: Path, *extra: str) -> Path:
        key = (str(file), extra)
        if key not in cache:
            out = tmp_path_factory.mktemp("cli") / "run"
            subprocess.run(
                [str(frfsweep_cli), "run", str(file), "--out", str(out), "--engine", "cpu",
                 "--quiet", *extra],
                check=True,
                cwd=ROOT,
            )
            cache[key] = out
        return cache[key]

    return run
