"""The results file: HDF5 layout, number types, lazy reading, windows, the older .npz files, refused files."""
from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from post_support import LABELS, N_STEPS, SPEED, synthetic_results
from vtsim.results import FORMAT, FORMAT_VERSION, Results


@pytest.fixture
def saved(tmp_path):
    res = synthetic_results(with_patches=True)
    res.channels["body.s"] = 1000.0 + SPEED * res.time[:, None] + np.array([[0.0, 12.6]])  # km-scale positions
    res.channels["body.y"] = 1e-3 * np.sin(res.time)[:, None] * np.ones((1, 2))
    res.labels["body"] = ["carbody", "bogie1"]
    res.units["body.s"] = res.units["body.y"] = "m"
    return res, res.save(tmp_path / "run.h5")


def test_file_layout_types_and_attributes(saved):
    res, path = saved
    assert path.suffix == ".h5"
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == FORMAT and f.attrs["format_version"] == FORMAT_VERSION
        assert f.attrs["n_steps"] == N_STEPS
        meta = json.loads(f["metadata"][()])
        assert meta["scenario"] == "synthetic post test" and meta["units"]["contact.normal_force"] == "N"
        q = f["contact/normal_force"]
        assert q.shape == (N_STEPS, len(LABELS)) and q.dtype == np.float32
        assert q.attrs["units"] == "N" and list(q.attrs["labels"]) == LABELS
        assert q.compression == "gzip" and q.shuffle and q.chunks[1:] == (len(LABELS),)
        assert f["time"].dtype == np.float64 and f["distance"].dtype == np.float64
        assert f["body/s"].dtype == np.float64 and f["body/y"].dtype == np.float32
        assert f["contact/active"].dtype == np.int8 and f["contact/kind"].dtype == np.int8
        assert f["patch/pressure"].dtype == np.float32 and f["patch/stick"].dtype == np.uint8
        assert list(f["patch/slot"][:]) == [0, 1, 2, 3]


def test_values_come_back_to_float32_resolution(saved):
    res, path = saved
    back = Results.load(path)
    assert back.n_steps == N_STEPS and back.status == "completed"
    assert back.labels["contact"] == LABELS and back.units["contact.normal_force"] == "N"
    assert set(back.channels) == set(res.channels)
    q = back["contact.normal_force"]
    assert q.dtype == np.float64
    # float32 keeps 24 bits of mantissa: relative error at most 2**-24
    np.testing.assert_allclose(q, res["contact.normal_force"], rtol=2.0 ** -24, atol=0)
    # float64 channels are exact: a 1 km track position to the last bit
    assert np.array_equal(back["body.s"], res["body.s"])
    assert np.array_equal(back["distance"], res["distance"]) and np.array_equal(back.time, res.time)
    assert np.array_equal(back["contact.kind"], res["contact.kind"])
    ps, ref = back.patch_set(3), res.patch_set(3)
    np.testing.assert_allclose(ps.pressure, ref.pressure, rtol=2.0 ** -24)
    assert ps.stick.dtype == bool and np.array_equal(ps.stick, ref.stick)
    assert back.patch_labels == LABELS


def test_loading_reads_only_what_is_asked(saved):
    res, path = saved
    back = Results.load(path)
    assert set(back.channels._cache) == {"distance"}  # metadata, time and distance only
    column = back.channel("contact.normal_force", "ws1.left.1")
    assert set(back.channels._cache) == {"distance"}  # one column read alone, nothing kept
    np.testing.assert_allclose(column, res.channel("contact.normal_force", "ws1.left.1"), rtol=2.0 ** -24)
    back["contact.force_x"]
    assert set(back.channels._cache) == {"distance", "contact.force_x"}
    with pytest.raises(KeyError, match="no item 'ws9.left.0'"):
        back.channel("contact.normal_force", "ws9.left.0")
    with pytest.raises(KeyError, match="no channel 'wheel.nothing'"):
        back["wheel.nothing"]


@pytest.mark.parametrize("lazy", [True, False])
def test_window_by_distance_and_time(saved, lazy):
    res, path = saved
    src = Results.load(path) if lazy else res
    # distance = SPEED t = 0.05 m per step: 0.5 m to 1.5 m are steps 10 to 30
    w = src.window(distance=(0.5, 1.5))
    assert w.n_steps == 21 and w.metadata["window"]["first_sample"] == 10
    np.testing.assert_allclose(w["contact.normal_force"], res["contact.normal_force"][10:31], rtol=2.0 ** -24)
    # patches were saved every 5th step: 10, 15, 20, 25, 30, counted from the window's start
    assert list(w.patches["patch.step"]) == [0, 5, 10, 15, 20] and w.n_saved_patches == 5
    np.testing.assert_allclose(w.patch_set(1).pressure, res.patch_set(3).pressure, rtol=2.0 ** -24)
    t = src.window(time=(0.1, 0.3))
    assert t.n_steps == 21 and np.allclose(t.time[[0, -1]], [0.1, 0.3])
    assert src.window(distance=(100.0, 200.0)).n_steps == 0
    with pytest.raises(ValueError, match="exactly one of distance"):
        src.window()
    with pytest.raises(ValueError, match="from <= to"):
        src.window(time=(0.3, 0.1))


def test_a_window_saves_as_a_results_file(saved, tmp_path):
    _, path = saved
    w = Results.load(path).window(distance=(0.5, 1.5))
    again = Results.load(w.save(tmp_path / "curve.h5"))
    assert again.n_steps == 21 and again.n_saved_patches == 5
    assert again.metadata["window"]["first_sample"] == 10


def test_saving_over_the_file_it_was_loaded_from(saved):
    res, path = saved
    back = Results.load(path)
    back.metadata["note"] = "checked"
    back.save(path)
    again = Results.load(path)
    assert again.metadata["note"] == "checked"
    np.testing.assert_allclose(again["contact.normal_force"], res["contact.normal_force"], rtol=2.0 ** -24)
    assert again.n_saved_patches == res.n_saved_patches


def test_a_replaced_file_is_not_read_as_the_old_one(saved, tmp_path):
    res, path = saved
    back = Results.load(path)
    res.save(path)  # another run's file at the same place
    with pytest.raises(ValueError, match="replaced by another one"):
        back["contact.normal_force"]


def test_older_npz_files_are_read_and_npz_is_still_written(tmp_path):
    res = synthetic_results(with_patches=True)
    # an .npz file as earlier versions wrote it (all slots' patches, no patch.slot)
    meta = {"scenario": "old", "units": res.units, "labels": res.labels, "format": "vtsim-results-1"}
    arrays = {"time": res.time, **res.channels, **res.patches, "__metadata__": np.array(json.dumps(meta))}
    np.savez_compressed(tmp_path / "old.npz", **arrays)
    old = Results.load(tmp_path / "old.npz")
    assert old.metadata["scenario"] == "old" and np.array_equal(old["contact.normal_force"],
                                                                  res["contact.normal_force"])
    assert old.patch_labels == LABELS and old.patch_set(0).n_patches == len(LABELS)
    path = res.save(tmp_path / "new.npz")
    assert path.suffix == ".npz" and np.array_equal(Results.load(path)["contact.y_rail"], res["contact.y_rail"])
    assert res.save(tmp_path / "plain").suffix == ".h5"


def test_files_that_are_not_results_are_refused(tmp_path):
    text = tmp_path / "notes.h5"
    text.write_text("not a results file\n")
    with pytest.raises(ValueError, match="not a vtsim results file"):
        Results.load(text)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["time"] = np.arange(3.0)
    with pytest.raises(ValueError, match="an HDF5 file, but not a vtsim results file"):
        Results.load(other)
    archive = tmp_path / "arrays.npz"
    np.savez(archive, a=np.arange(3))
    with pytest.raises(ValueError, match="not a vtsim results file"):
        Results.load(archive)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        Results.load(tmp_path / "missing.h5")
    newer = tmp_path / "newer.h5"
    synthetic_results().save(newer)
    with h5py.File(newer, "a") as f:
        f.attrs["format_version"] = FORMAT_VERSION + 1
    with pytest.raises(ValueError, match="a newer vtsim wrote it"):
        Results.load(newer)


def test_patches_of_some_slots_map_to_their_contacts(tmp_path):
    from vtsim.post.patches import contact_cases

    full = synthetic_results(with_patches=True)
    # the patches of the leading wheel only (its tread and flange, slots 0 and 1 of the contact labels)
    part = synthetic_results(with_patches=True)
    part.patches = {k: (v[:, :2] if k != "patch.step" else v) for k, v in part.patches.items()}
    part.patches["patch.slot"] = np.array([0, 1])
    assert part.patch_labels == ["ws1.left.0", "ws1.left.1"]
    back = Results.load(part.save(tmp_path / "part.h5"))
    for res in (part, back):
        cases = contact_cases(res)
        ref = contact_cases(full, contacts="ws1.")
        assert set(cases.wheel) == {"ws1.left"}
        assert np.array_equal(cases.step, ref.step) and np.array_equal(cases.kind, ref.kind)
        np.testing.assert_allclose(cases.patches.normal_force, ref.patches.normal_force, rtol=2.0 ** -24)
        np.testing.assert_allclose(cases.y_rail, ref.y_rail, rtol=2.0 ** -24)
    with pytest.raises(ValueError, match="patches are stored for ws1.left.0, ws1.left.1"):
        contact_cases(back, contacts="ws2.")
