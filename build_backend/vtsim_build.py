"""The package's build backend: setuptools, with the project's own dependencies available while building.

``setup.py`` compiles vtsim's numba kernels during the build (a short run of a shipped scenario, see
:mod:`vtsim._precompile`), which imports numba, numpy, scipy and exudyn. The requirements of a wheel build are
therefore setuptools' plus the ``[project] dependencies`` of ``pyproject.toml``, read from there so that the two
lists cannot drift apart. An editable install does not compile ahead and needs setuptools only.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

from setuptools import build_meta as _orig
from setuptools.build_meta import *  # noqa: F401,F403  (every hook that is not overridden here)

_PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"


def _project_dependencies() -> list[str]:
    with open(_PYPROJECT, "rb") as f:
        return list(tomllib.load(f)["project"].get("dependencies", []))


def get_requires_for_build_wheel(config_settings=None):
    return _orig.get_requires_for_build_wheel(config_settings) + _project_dependencies()
