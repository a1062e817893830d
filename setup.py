"""Build hook: ship the top-level parameter sets and scenarios as package data.

The repository keeps ``vehicles/``, ``tracks/`` and ``examples/`` at its top level (where users look for them);
a wheel needs them inside the package, so ``build_py`` copies them to ``vtsim/data/`` in the build tree.
"""
import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
DATA_DIRS = ("vehicles", "tracks", "examples")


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


setup(cmdclass={"build_py": BuildPyWithData})
