"""Shared pytest fixtures and paths."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
UE_ADL = SHARED / "data" / "ue-adl"


def require_ue_adl() -> Path:
    """Skip the calling test when the human recordings are not present."""
    if not (UE_ADL / "README.md").exists():
        pytest.skip(f"human recordings not found at {UE_ADL} (they live in ../shared/data/ue-adl, outside the repository)")
    return UE_ADL


@pytest.fixture(scope="session", autouse=True)
def bus_logins(tmp_path_factory) -> Path:
    """The bus logins of the whole test session (runtimes and tools, subprocesses included),
    never the user's own ~/.config/hlrobot/bus."""
    import os

    folder = tmp_path_factory.mktemp("bus-logins")
    os.environ["HLROBOT_BUS_DIR"] = str(folder)
    return folder


@pytest.fixture
def ue_adl() -> Path:
    return require_ue_adl()
