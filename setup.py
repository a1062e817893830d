"""Build hooks: ship the top-level parameter sets and scenarios as package data, and the compiled kernels.

The repository keeps ``vehicles/``, ``tracks/`` and ``examples/`` at its top level (where users look for them);
a wheel needs them inside the package, so ``build_py`` copies them to ``vtsim/data/`` in the build tree.

It then compiles the numba kernels of the built copy (:mod:`vtsim._precompile`: a short run of a shipped scenario),
so that numba's cache files (``__pycache__/*.nbi``, ``*.nbc``) are installed with the package and the first run
does not spend one to two minutes compiling. The machine code is for the CPU and the numba version of the build: a
wheel built elsewhere compiles again on its first run, as numba always does. ``VTSIM_PRECOMPILE=0`` skips the step;
a failure of it only warns (the kernels then compile on the first run). An editable install compiles on first use,
into the source tree.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
DATA_DIRS = ("vehicles", "tracks", "examples")


def precompile(build_lib: Path) -> None:
    """Compile the kernels of the package in ``build_lib`` into its ``__pycache__`` folders (best effort)."""
    if os.environ.get("VTSIM_PRECOMPILE", "1").strip() in ("0", "no", "false", ""):
        print("vtsim: VTSIM_PRECOMPILE=0, the kernels compile on the first run")
        return
    env = dict(os.environ)
    # numba must write next to the built sources (not to a cache folder of the user's) and compile for real
    for name in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT", "NUMBA_CACHE_LOCATOR_CLASSES", "VTSIM_PATH"):
        env.pop(name, None)
    # the build environment's own path entries stay (an isolated build passes its packages that way)
    env["PYTHONPATH"] = os.pathsep.join([str(build_lib)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep)
                                                            if p])
    env["PYTHONDONTWRITEBYTECODE"] = "1"  # no .pyc in the wheel: the installer writes its own
    env["VTSIM_TABLE_CACHE"] = "0"  # and no contact table in the user's cache
    # cache files of an earlier build in the same build folder would be shipped too, though never used again
    for stale in [*build_lib.glob("vtsim/**/__pycache__/*.nbi"), *build_lib.glob("vtsim/**/__pycache__/*.nbc")]:
        stale.unlink()
    print("vtsim: compiling the numba kernels (one to two minutes; VTSIM_PRECOMPILE=0 skips it)", flush=True)
    try:
        r = subprocess.run([sys.executable, "-m", "vtsim._precompile", "-v"], cwd=build_lib, env=env,
                           capture_output=True, text=True, timeout=1800)
    except (OSError, subprocess.SubprocessError) as exc:
        print(f"vtsim: WARNING: the kernels were not compiled ({exc}); they compile on the first run")
        return
    print(r.stdout + r.stderr)
    if r.returncode != 0:
        print("vtsim: WARNING: the kernels were not compiled (see above); they compile on the first run")


class BuildPyWithData(build_py):
    def run(self):
        super().run()
        if self.editable_mode:
            return
        target = Path(self.build_lib) / "vtsim" / "data"
        for name in DATA_DIRS:
            src = HERE / name
            if not src.is_dir():
                continue
            dst = target / name
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.png", "*.npz", "*.h5"))
        precompile(Path(self.build_lib).resolve())


setup(cmdclass={"build_py": BuildPyWithData})
