"""The Python examples of README.md and docs/*.md run as written, and the docstring examples pass doctest.

Each ```python block is executed in a fresh namespace; the blocks of one document run in order in one temporary
working directory, so a block may read a file an earlier block of the same document wrote (the README saves a run
that its next block reads). Documents are read from the repository, not from an installed copy.

Three documents need input a user has and the document does not create:

* ``docs/post.md`` loads the results files of two runs (``run.h5``, ``run2.h5``): the test writes them from the
  synthetic run of ``tests/post_support.py`` (two realisations);
* ``docs/contact.md`` shows ``ContactModel.solve`` on the reader's input arrays (``d``, ``A``, ``B``, ``xi``, ...):
  the test defines them for two contacts (the first worked Hertz case of Kalker 1990 app. E, with small creepages);
* ``docs/study.md`` reads a study's ``summary.csv``: the test writes one with the columns it uses.

The README's first block simulates the metro car (about a minute, most of it building the contact tables), so the
README is marked ``slow``. The documented ways of reading a results file (the literal blocks of the
:mod:`vtsim.results` docstring and the README's h5py block) run without the simulation too, on a file of the same
layout written here.
"""
from __future__ import annotations

import doctest
import importlib
import pkgutil
import re
from pathlib import Path

import numpy as np
import pytest

import vtsim
from post_support import synthetic_results

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```", re.MULTILINE | re.DOTALL)

#: Documents whose examples simulate (minutes of wall time): run with the slow tests.
SLOW = {"README.md"}


def python_blocks(path: Path) -> list[str]:
    """The ```python blocks of a Markdown file, in order."""
    return [m.group(1) for m in FENCE.finditer(path.read_text(encoding="utf-8"))]


def _contact_inputs() -> dict:
    """Input arrays of the ``docs/contact.md`` example: two contacts (P = 2)."""
    n = 2
    return dict(d=np.full(n, 8.19e-5), A=np.full(n, 1.015), B=np.full(n, 0.4215), xi=np.array([-1e-3, 2e-4]),
                eta=np.array([5e-4, 0.0]), phi=np.zeros(n), V=np.full(n, 20.0), y_rail=np.zeros(n),
                s=np.array([0.0, 10.0]), Fn=np.full(n, 100e3))


def _post_inputs(directory: Path) -> dict:
    """Results files of the ``docs/post.md`` example, from the synthetic run of the post tests."""
    synthetic_results(with_patches=True, seed=0).save(directory / "run.h5")
    synthetic_results(with_patches=True, seed=1).save(directory / "run2.h5")
    return {}


def _study_inputs(directory: Path) -> dict:
    """The summary table the ``docs/study.md`` example reads, with the columns it uses (values of the shipped
    seven-curve study's R300 cases)."""
    folder = directory / "studies" / "study_yang2022_curves"
    folder.mkdir(parents=True)
    (folder / "summary.csv").write_text(
        "case,radius_m,gauge_corner_mu,ws1.right.TFI_mean_N,ws1.right.EI_mean_N\n"
        "R300-dry,300.0,,79.6,447.3\nR300-lub0.1,300.0,0.1,104.2,215.8\n")
    return {}


#: Per document: what the test provides before its blocks run (returns names for every block's namespace).
SETUP = {"contact.md": lambda directory: _contact_inputs(), "post.md": _post_inputs, "study.md": _study_inputs}


def _document_params():
    for path in DOCUMENTS:
        marks = [pytest.mark.slow] if path.name in SLOW else []
        yield pytest.param(path, id=path.name, marks=marks)


def test_every_document_is_found():
    # the snippet test reads the documents it is meant to check (a renamed folder would silently test nothing)
    names = {p.name for p in DOCUMENTS}
    assert {"README.md", "post.md", "fe.md", "geometry.md", "track.md", "contact.md"} <= names
    assert python_blocks(ROOT / "README.md"), "README.md has no ```python block"


@pytest.mark.parametrize("path", list(_document_params()))
def test_document_snippets_run(path, tmp_path, monkeypatch):
    blocks = python_blocks(path)
    if not blocks:
        pytest.skip(f"{path.name} has no ```python block")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    provided = SETUP.get(path.name, lambda directory: {})(tmp_path)
    for i, code in enumerate(blocks):
        namespace = {"__name__": f"snippet_{path.stem}_{i}", **provided}
        try:
            exec(compile(code, f"{path.name}[python block {i}]", "exec"), namespace)
        except Exception as exc:  # the document and block in the failure message
            raise AssertionError(f"{path.name}, python block {i} failed: {exc!r}\n{code}") from exc


def literal_blocks(text: str) -> list[str]:
    """The literal blocks of a reStructuredText docstring: the indented lines after a paragraph ending in ``::``."""
    import textwrap

    lines = text.splitlines()
    blocks = []
    for i, line in enumerate(lines):
        if not line.rstrip().endswith("::"):
            continue
        indent = len(line) - len(line.lstrip())
        body = []
        for nxt in lines[i + 1:]:
            if nxt.strip() and len(nxt) - len(nxt.lstrip()) <= indent:
                break
            body.append(nxt)
        blocks.append(textwrap.dedent("\n".join(body)).strip() + "\n")
    return blocks


def _curving_run(directory: Path) -> None:
    """A results file as a run of the main job writes it (300 m at 60 km/h, 8 wheels), saved as ``run.h5`` and as
    ``R400.h5`` (the names the documents read), with synthetic values."""
    from vtsim.results import Results

    t = np.arange(0.0, 18.0, 0.01)
    wheels = [f"ws{i}.{side}" for i in range(1, 5) for side in ("left", "right")]
    q = 51.6e3 + 1e3 * np.sin(t)[:, None] * np.arange(1, 9)
    res = Results(time=t, channels={"distance": 300.0 / 18.0 * t, "wheel.Q": q, "wheel.Y_over_Q": q / 2e5,
                                    "contact.normal_force": q[:, :2]},
                  units={"time": "s", "distance": "m", "wheel.Q": "N", "wheel.Y_over_Q": "1",
                         "contact.normal_force": "N"},
                  labels={"wheel": wheels, "contact": ["ws1.left.0", "ws1.right.0"]}, metadata={"status": "completed"})
    res.save(directory / "run.h5")
    res.save(directory / "R400.h5")


def _standalone_snippets():
    """The documented ways of reading a results file: the literal blocks of the vtsim.results docstring that read
    ``run.h5``, and the README's Python blocks that read a results file with h5py."""
    import vtsim.results

    for i, code in enumerate(literal_blocks(vtsim.results.__doc__)):
        if "run.h5" in code:
            yield pytest.param(code, id=f"vtsim.results-{i}")
    for i, code in enumerate(python_blocks(ROOT / "README.md")):
        if "h5py" in code:
            yield pytest.param(code, id=f"README-{i}")


def test_the_reading_snippets_are_found():
    ids = [p.id for p in _standalone_snippets()]
    assert any(i.startswith("vtsim.results") for i in ids) and any(i.startswith("README") for i in ids), ids


@pytest.mark.parametrize("code", list(_standalone_snippets()))
def test_reading_a_results_file_as_documented(code, tmp_path, monkeypatch):
    # the snippets that read a results file run on a file written as a run writes it (not slow: no simulation)
    monkeypatch.chdir(tmp_path)
    _curving_run(tmp_path)
    namespace = {"__name__": "snippet_reading"}
    if "Results.load" in code and "import" not in code.split("Results.load")[0]:
        from vtsim.results import Results

        namespace["Results"] = Results  # the docstring's own module
    exec(compile(code, "reading snippet", "exec"), namespace)


def _vtsim_modules():
    """Every module of the vtsim package (imported to read its docstrings)."""
    names = ["vtsim"]
    for info in pkgutil.walk_packages(vtsim.__path__, prefix="vtsim."):
        if info.name.split(".")[-1] == "__main__":
            continue  # running it would start the command line
        names.append(info.name)
    return sorted(names)


def test_docstring_examples():
    # every ">>>" example in the package's docstrings, through doctest; the examples carry reference values
    # (e.g. the power density of Scott et al. 2014 in vtsim.post.temperature)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    examples = 0
    for name in _vtsim_modules():
        module = importlib.import_module(name)
        for test in finder.find(module, name):
            examples += len(test.examples)
            runner.run(test)
    result = runner.summarize(verbose=False)
    assert examples >= 3, "the docstring examples were not found"
    assert result.failed == 0, f"{result.failed} of {result.attempted} docstring examples failed (output above)"
