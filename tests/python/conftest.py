"""Shared fixtures: paths of the built tools."""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENGINE_SIM = ROOT / "build" / "bin" / "engine_sim"


@pytest.fixture(scope="session")
def engine_sim() -> Callable[..., subprocess.CompletedProcess[str]]:
    if not ENGINE_SIM.exists():
        pytest.fail(f"{ENGINE_SIM} missing: run `make` first")

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [str(ENGINE_SIM), *args],
            capture_output=True,
            text=True,
            check=False,
            timeout=300,
        )

    return run
