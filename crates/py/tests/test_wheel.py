"""The module ships as one abi3 wheel for every CPython from 3.9 on, built by `maturin build`, and
installs from the repository root as from crates/py. Builds use the dev profile (the tests'
artefacts) through MATURIN_PEP517_ARGS; a user's `pip install` builds the release profile."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
SMOKE = ("import mdlsim, sys; r = mdlsim.preset('exp1-potato').run(); "
         "print(sys.version_info[:2], mdlsim.__version__, r.end)")


def run(*args, **kw):
    done = subprocess.run(args, capture_output=True, text=True, **kw)
    assert done.returncode == 0, f"{args}: {done.stdout[-2000:]}\n{done.stderr[-4000:]}"
    return done.stdout


def fresh_venv(python: str, where: Path) -> Path:
    run(python, "-m", "venv", str(where))
    return where / "bin" / "python"


def version_of(python: str):
    done = subprocess.run([python, "-c", "import sys; print(*sys.version_info[:2])"],
                          capture_output=True, text=True)
    return tuple(map(int, done.stdout.split())) if done.returncode == 0 else None


def other_interpreters():
    """CPythons other than this one, on PATH or installed by pyenv: the oldest from 3.9 on
    (the oldest the wheel claims) and the newest."""
    candidates = [shutil.which(f"python3.{minor}") for minor in range(9, 16)]
    pyenv = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "versions"
    candidates += [str(p) for p in sorted(pyenv.glob("3.*/bin/python3"))]
    found = {}
    for path in filter(None, candidates):
        version = version_of(path)
        if version and version >= (3, 9) and version != sys.version_info[:2]:
            found.setdefault(version, path)
    versions = sorted(found)
    return [found[v] for v in sorted({versions[0], versions[-1]})] if versions else []


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    maturin = Path(sys.executable).parent / "maturin"
    run(str(maturin), "build", "--out", str(out), cwd=REPO / "crates" / "py")
    wheels = list(out.glob("*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


def test_one_abi3_wheel_for_cpython_3_9_on(wheel):
    assert wheel.name.startswith("mdlsim-") and "-cp39-abi3-" in wheel.name, wheel.name


def test_the_wheel_installs_and_runs_on_other_cpythons(wheel, tmp_path):
    others = other_interpreters()
    # This machine kind has several CPythons (pyenv); a machine with only one fails here
    # rather than passing without checking the claim.
    assert others, "no CPython ≥ 3.9 besides this one, on PATH or under pyenv"
    for python in others:
        venv = fresh_venv(python, tmp_path / Path(python).name)
        run(str(venv), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", str(wheel))
        out = run(str(venv), "-c", SMOKE)
        assert out.strip().endswith("completed"), out


def test_pip_installs_the_module_from_the_repository_root(tmp_path):
    venv = fresh_venv(sys.executable, tmp_path / "root")
    env = dict(os.environ, MATURIN_PEP517_ARGS="--profile dev")
    run(str(venv), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", str(REPO),
        env=env)
    out = run(str(venv), "-c", SMOKE, cwd=tmp_path)
    assert out.strip().endswith("completed"), out
