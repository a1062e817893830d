"""The disk cache of contact tables (vtsim.geometry.table_cache): exact, keyed by every input, robust to bad files."""
import os

import numpy as np
import pytest

from vtsim import profiles as P
from vtsim.geometry import WheelRailPair
from vtsim.geometry import table_cache as tc
from vtsim.geometry.table import ContactTable

from _geometry_cases import R0, s1002_uic60_pair

# a small grid: the cache does not care about the size, the tests about their time
GRID = ((-0.006, 0.006), 25, (-0.01, 0.01), 3)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv("VTSIM_CACHE_DIR", str(d))
    monkeypatch.delenv("VTSIM_TABLE_CACHE", raising=False)
    monkeypatch.delenv("VTSIM_CACHE_MAX_MB", raising=False)
    return d


@pytest.fixture(scope="module")
def pair():
    return s1002_uic60_pair()


@pytest.fixture(scope="module")
def fresh(pair):
    return ContactTable.build(pair, *GRID)


def _assert_same(a, b):
    for name in ("dy", "yaw", "roll", "_packed", "_strips"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), name
    assert a.meta == b.meta


def _no_build(monkeypatch):
    def refuse(*args, **kw):
        raise AssertionError("the table was built although the cache holds it")

    monkeypatch.setattr(ContactTable, "build", classmethod(refuse))


def test_cached_table_equals_the_built_one(cache, pair, fresh, monkeypatch):
    first = tc.cached_table(pair, *GRID)
    _assert_same(first, fresh)
    files = tc.cache_files()
    assert len(files) == 1 and files[0].parent == cache
    _no_build(monkeypatch)
    loaded = tc.cached_table(pair, *GRID)
    _assert_same(loaded, fresh)
    dy, yaw = np.array([-0.0041, 0.0, 0.0033]), np.array([0.004, -0.002, 0.0])
    a, b = fresh.contact_points(dy, 1e-5, 1e-4, yaw), loaded.contact_points(dy, 1e-5, 1e-4, yaw)
    for name in ("active", "gap", "position", "normal", "strip_gap", "strip_y"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_the_key_follows_every_input(pair):
    base = tc.table_key(pair, *GRID)
    assert tc.table_key(s1002_uic60_pair(), *GRID) == base  # the same inputs, another object
    wheel, rail = P.wheel_profile("S1002"), P.rail_profile("60E1", inclination=0.0)
    bumped = P.Profile(wheel.y, wheel.z + 1e-9 * np.exp(-((wheel.y - 0.01) / 0.005) ** 2), kind="wheel",
                       name=wheel.name, flange_back=wheel.flange_back)
    kw = dict(nominal_radius=R0, gauge=1.435, back_to_back=1.360, rail_inclination=1 / 40)
    variants = {
        "wheel points": WheelRailPair(bumped, rail, **kw),
        "rail profile": WheelRailPair(wheel, P.rail_profile("54E1", inclination=0.0), **kw),
        "flange back": WheelRailPair(wheel.with_flange_back(wheel.flange_back + 1e-3), rail, **kw),
        "nominal radius": WheelRailPair(wheel, rail, **{**kw, "nominal_radius": R0 + 1e-3}),
        "gauge": WheelRailPair(wheel, rail, **{**kw, "gauge": 1.436}),
        "back to back": WheelRailPair(wheel, rail, **{**kw, "back_to_back": 1.361}),
        "inclination": WheelRailPair(wheel, rail, **{**kw, "rail_inclination": 1 / 20}),
        "strips": WheelRailPair(wheel, rail, **kw, n_strips=21),
    }
    keys = {name: tc.table_key(p, *GRID) for name, p in variants.items()}
    dy, n_dy, yaw, n_yaw = GRID
    keys["dy grid"] = tc.table_key(pair, dy, n_dy + 2, yaw, n_yaw)
    keys["yaw range"] = tc.table_key(pair, dy, n_dy, (-0.02, 0.02), n_yaw)
    keys["roll axis"] = tc.table_key(pair, dy, n_dy, yaw, n_yaw, roll_range=(-0.004, 0.004), n_roll=3)
    assert base not in keys.values(), [k for k, v in keys.items() if v == base]
    assert len(set(keys.values())) == len(keys)


def test_the_key_follows_the_table_code(pair, monkeypatch):
    base = tc.table_key(pair, *GRID)
    monkeypatch.setattr(tc, "_CODE_HASH", "another version of the geometry code")
    assert tc.table_key(pair, *GRID) != base


@pytest.mark.parametrize("damage", ["garbage", "truncated", "other table"])
def test_a_bad_file_is_built_again(cache, pair, fresh, damage):
    tc.cached_table(pair, *GRID)
    (path,) = tc.cache_files()
    raw = path.read_bytes()
    if damage == "garbage":
        path.write_bytes(b"not a table" * 100)
    elif damage == "truncated":
        path.write_bytes(raw[: len(raw) // 2])
    else:  # a valid file of another key under this name
        other = tc.table_key(pair, GRID[0], GRID[1] + 2, GRID[2], GRID[3])
        tc._write(path, other, fresh)
    table = tc.cached_table(pair, *GRID)
    _assert_same(table, fresh)
    assert tc._read(path, tc.table_key(pair, *GRID)) is not None  # replaced by a good file


def test_off_switch_and_unwritable_folder(cache, pair, fresh, monkeypatch):
    monkeypatch.setenv("VTSIM_TABLE_CACHE", "0")
    _assert_same(tc.cached_table(pair, *GRID), fresh)
    assert not cache.exists()
    monkeypatch.delenv("VTSIM_TABLE_CACHE")
    cache.write_text("a file where the folder should be")
    with pytest.warns(UserWarning, match="not cached"):
        table = tc.cached_table(pair, *GRID)
    _assert_same(table, fresh)


def test_size_limit_drops_the_least_recently_used(cache, fresh):
    keys = [f"{i:064x}" for i in range(3)]
    for i, key in enumerate(keys):
        tc._write(tc.table_path(key), key, fresh)
        os.utime(tc.table_path(key), (1e9 + i, 1e9 + i))
    size = tc.table_path(keys[0]).stat().st_size
    assert tc.prune(limit=int(2.5 * size)) == 1
    assert [p.name for p in tc.cache_files()] == [tc.table_path(k).name for k in keys[1:]]
    n, removed = tc.clear()
    assert n == 2 and removed == 2 * size and tc.cache_files() == []


def test_cache_folder_order(monkeypatch, tmp_path):
    monkeypatch.delenv("VTSIM_CACHE_DIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert tc.cache_dir() == tmp_path / "home" / ".cache" / "vtsim"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert tc.cache_dir() == tmp_path / "xdg" / "vtsim"
    monkeypatch.setenv("VTSIM_CACHE_DIR", str(tmp_path / "mine"))
    assert tc.cache_dir() == tmp_path / "mine"


def test_cache_command(cache, fresh, capsys):
    from vtsim.cli import main

    tc._write(tc.table_path("0" * 64), "0" * 64, fresh)
    assert main(["cache"]) == 0
    out = capsys.readouterr().out
    assert str(cache) in out and "tables:  1" in out
    assert main(["cache", "clear"]) == 0
    assert "removed 1 cached contact table " in capsys.readouterr().out
    assert tc.cache_files() == []
