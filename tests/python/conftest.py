"""Shared fixtures: paths of the native build's binaries."""

from __future__ import annotations

import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
NATIVE_BIN = REPO / "build" / "native" / "bin"


@pytest.fixture(scope="session")
def rov_sil() -> pathlib.Path:
    exe = NATIVE_BIN / "rov_sil"
    if not exe.exists():
        pytest.fail(f"{exe} is missing: run `make native` first (make test does)")
    return exe
