"""Shared fixtures: the samples folder, the dyad tool, the paper's four-bar."""

import os
import pathlib

import pytest

SAMPLES = pathlib.Path(os.environ.get("DYAD_SAMPLES", pathlib.Path(__file__).resolve().parents[2]))
TOOL = os.environ.get("DYAD_TOOL", "")


@pytest.fixture(scope="session")
def samples() -> pathlib.Path:
    return SAMPLES


@pytest.fixture(scope="session")
def fourbar_path() -> pathlib.Path:
    return SAMPLES / "fourbar.yaml"


@pytest.fixture()
def fourbar(fourbar_path):
    import dyad

    return dyad.load(fourbar_path)
