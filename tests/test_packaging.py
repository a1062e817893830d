"""The package build: its requirements, and the kernels it compiles ahead of the first run (vtsim._precompile)."""
import importlib.util
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import vtsim

REPO = Path(__file__).resolve().parents[1]
ROOT = Path(vtsim.__file__).resolve().parent


def test_a_wheel_build_has_the_project_dependencies():
    """The build compiles the kernels with a run of a scenario, so it needs every dependency of the project."""
    spec = importlib.util.spec_from_file_location("vtsim_build", REPO / "build_backend" / "vtsim_build.py")
    backend = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(backend)
    with open(REPO / "pyproject.toml", "rb") as f:
        project = tomllib.load(f)
    assert project["build-system"]["build-backend"] == "vtsim_build"
    assert project["build-system"]["backend-path"] == ["build_backend"]
    deps = project["project"]["dependencies"]
    assert deps and set(deps) <= set(backend._project_dependencies())


_RUN = """
import sys
import numba
import vtsim
vtsim.simulate("metro_curve_R400", duration=0.05)
kernels = {id(k): k for m in list(sys.modules.values()) if getattr(m, "__name__", "").startswith("vtsim.")
           for k in vars(m).values() if isinstance(k, numba.core.registry.CPUDispatcher)}.values()
print(sum(sum(k.stats.cache_misses.values()) for k in kernels), sum(sum(k.stats.cache_hits.values()) for k in kernels))
"""


@pytest.mark.slow
def test_the_precompiling_run_covers_a_run(tmp_path):
    """After ``python -m vtsim._precompile`` (what the build runs) in a fresh copy of the package, a run of the main
    scenario (longer than the precompiling one) compiles nothing: every kernel it calls,
    with the argument types it calls it with, is in the cache. About two minutes: it compiles every kernel."""
    site = tmp_path / "site"
    shutil.copytree(ROOT, site / "vtsim", ignore=shutil.ignore_patterns("__pycache__"))
    if not (site / "vtsim" / "data").is_dir():  # a checkout: the scenarios are at the top level
        for name in ("vehicles", "tracks", "examples"):
            shutil.copytree(REPO / name, site / "vtsim" / "data" / name)
    env = dict(os.environ, PYTHONPATH=str(site), NUMBA_DISABLE_JIT="0", VTSIM_TABLE_CACHE="0")
    env.pop("NUMBA_CACHE_DIR", None)
    r = subprocess.run([sys.executable, "-m", "vtsim._precompile"], env=env, cwd=tmp_path, capture_output=True,
                       text=True, timeout=1800)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-c", _RUN], env=env, cwd=tmp_path, capture_output=True, text=True,
                       timeout=1800)
    assert r.returncode == 0, r.stderr
    misses, hits = map(int, r.stdout.split()[-2:])
    assert misses == 0 and hits > 0, r.stdout
