"""The disk cache of the compiled kernels cannot go stale across files.

numba's own cache checks only the source file of the function it compiled: after an edit to a kernel in another
file that the cached function calls, it would load the old machine code (numba's GitHub report no. 1833). vtsim stamps every
kernel's cache with a hash of all kernel sources (:mod:`vtsim._jit`). The end-to-end test edits a callee in a copy
of the package and checks that the caller's result follows the edit.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import vtsim
from vtsim import _jit

ROOT = Path(vtsim.__file__).resolve().parent


def test_every_kernel_module_is_in_the_stamp():
    stamped = set()
    for entry in _jit.KERNEL_PACKAGES:
        path = ROOT / entry
        stamped |= set(path.rglob("*.py")) if path.is_dir() else {path}
    users = {p for p in ROOT.rglob("*.py") if re.search(r"^@(_?kernel)\b", p.read_text(), re.M)}
    assert users, "no kernels found"
    assert users <= stamped, sorted(str(p.relative_to(ROOT)) for p in users - stamped)
    # and no module compiles with numba directly, around the decorator
    direct = [p for p in ROOT.rglob("*.py") if p.name != "_jit.py" and re.search(r"\bnjit\b|numba\.jit", p.read_text())]
    assert not direct, direct


def test_vtsim_kernels_use_the_package_stamp():
    from vtsim.contact.shen import shen_patch

    locator = shen_patch._cache._impl.locator
    assert isinstance(locator, _jit.PackageStampLocator)
    assert _jit.source_stamp() in locator.get_source_stamp()


_CALL = """
import numpy as np
from vtsim.contact import Material
from vtsim.contact.kalker import creep_coefficients
from vtsim.contact.shen import shen_hedrick_elkins
a, b = np.array([5e-3]), np.array([4e-3])
out = shen_hedrick_elkins(np.array([50e3]), a, b, np.array([1e-4]), np.array([0.0]), np.array([0.0]), np.array([0.3]),
                          Material(), creep_coefficients(a, b, 0.28))
print(repr(float(out["force_x"][0])))
"""


def test_edit_of_a_callee_in_another_file_recompiles_the_caller(tmp_path):
    """Shen-Hedrick-Elkins (shen.py, cached after the first run) calls Kalker's linear theory (kalker.py): doubling
    the linear longitudinal force in kalker.py must double the result of the next run (the saturation factor
    at this small creepage is ~1)."""
    pkg = tmp_path / "vtsim"
    shutil.copytree(ROOT, pkg, ignore=shutil.ignore_patterns("__pycache__", "data"))
    env = dict(os.environ, PYTHONPATH=str(tmp_path), NUMBA_DISABLE_JIT="0")
    env.pop("NUMBA_CACHE_DIR", None)

    def run():
        r = subprocess.run([sys.executable, "-c", _CALL], env=env, capture_output=True, text=True, cwd=tmp_path,
                           timeout=600)
        assert r.returncode == 0, r.stderr
        return float(r.stdout.strip())

    first = run()
    assert any((pkg / "contact" / "__pycache__").glob("shen.*.nbi")), "the caller was not cached"
    kalker = pkg / "contact" / "kalker.py"
    src = kalker.read_text()
    assert "    fx = -G * ab * c11 * xi\n" in src
    kalker.write_text(src.replace("    fx = -G * ab * c11 * xi\n", "    fx = -2.0 * G * ab * c11 * xi\n", 1))
    second = run()
    assert abs(second / first - 2.0) < 0.05, (first, second)



_HITS = _CALL + """
import sys
import numba
kernels = {id(k): k for m in list(sys.modules.values()) if getattr(m, "__name__", "").startswith("vtsim.")
           for k in vars(m).values() if isinstance(k, numba.core.registry.CPUDispatcher)}.values()
print(sum(sum(k.stats.cache_hits.values()) for k in kernels), sum(sum(k.stats.cache_misses.values()) for k in kernels))
"""


def test_shipped_machine_code_serves_a_cache_elsewhere(tmp_path):
    """The package's own __pycache__ (as a built package ships it) is copied to the folder numba caches in when it
    cannot use the package's folder (here NUMBA_CACHE_DIR, which numba prefers; a read-only installation sends it to
    the user's folder alike): the kernels load, nothing compiles. Sources with new modification times (as an
    installer writes them) keep their cache valid too: the stamp has no paths or times."""
    pkg = tmp_path / "site" / "vtsim"
    shutil.copytree(ROOT, pkg, ignore=shutil.ignore_patterns("__pycache__", "data"))
    env = dict(os.environ, PYTHONPATH=str(pkg.parent), NUMBA_DISABLE_JIT="0")
    env.pop("NUMBA_CACHE_DIR", None)

    def run(**extra):
        r = subprocess.run([sys.executable, "-c", _HITS], env={**env, **extra}, capture_output=True, text=True,
                           cwd=tmp_path, timeout=600)
        assert r.returncode == 0, r.stderr
        value, hits, misses = r.stdout.split()
        return value, int(hits), int(misses)

    value, hits, misses = run()
    assert hits == 0 and misses > 0 and any((pkg / "contact" / "__pycache__").glob("shen.shen_patch-*.nbi"))
    for f in pkg.rglob("*.py"):
        os.utime(f, (1e9, 1e9))
    value2, hits, misses = run()
    assert (value2, misses) == (value, 0) and hits > 0
    elsewhere = tmp_path / "user-cache"
    assert run(NUMBA_CACHE_DIR=str(elsewhere)) == (value, hits, 0)
    assert any(elsewhere.rglob("shen.shen_patch-*.nbi"))
