"""Shared fixtures: the CLI binary (for comparisons with `mdlsim export` and `mdlsim sweep`) and
one mission run once per session."""

import os
import shutil
from pathlib import Path

import pytest

import mdlsim


@pytest.fixture(scope="session")
def mdlsim_bin() -> str:
    """The `mdlsim` CLI that scripts/test-python.sh built (MDLSIM_BIN), else one on PATH."""
    path = os.environ.get("MDLSIM_BIN") or shutil.which("mdlsim")
    if not path or not Path(path).is_file():
        pytest.fail("the mdlsim CLI is needed: set MDLSIM_BIN (scripts/test-python.sh does)")
    return path


@pytest.fixture(scope="session")
def potato() -> mdlsim.Result:
    """Experiment one, potato, full error set, seed 11."""
    sc = mdlsim.preset("exp1-potato")
    sc.seed = 11
    return sc.run()


@pytest.fixture(scope="session")
def team() -> mdlsim.Result:
    """Experiment two, two robots, full error set, seed 5."""
    sc = mdlsim.preset("exp2-2robots-full")
    sc.seed = 5
    return sc.run()
