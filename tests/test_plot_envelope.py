"""The plots' reduction of long signals to the minimum and maximum of each bin."""
import numpy as np

from vtsim.plot.curving import envelope


def test_short_signals_are_plotted_whole():
    x = np.arange(100.0)
    y = np.sin(x)
    xe, ye = envelope(x, y, bins=50)
    assert xe is x and ye is y


def test_envelope_keeps_every_bins_extremes_in_order():
    rng = np.random.default_rng(3)
    n, bins = 18_001, 2000
    x = np.linspace(0.0, 300.0, n)
    y = rng.normal(size=n)
    y[12_345] = 40.0           # a spike: a peak the figure must show
    xe, ye = envelope(x, y, bins=bins)
    assert len(xe) <= 2 * bins + n % bins
    assert np.all(np.diff(xe) > 0)                     # time order kept
    assert ye.max() == 40.0 and ye.min() == y.min()    # the extremes of the whole signal
    # in every bin of samples, the kept points hold that bin's minimum and maximum
    per = n // bins
    for k in rng.integers(0, bins, 50):
        seg = slice(k * per, (k + 1) * per)
        kept = ye[(xe >= x[seg][0]) & (xe <= x[seg][-1])]
        assert kept.max() == y[seg].max() and kept.min() == y[seg].min()


def test_envelope_leaves_gaps_where_a_bin_is_all_nan():
    y = np.full(10_000, np.nan)
    y[:5000] = 1.0
    xe, ye = envelope(np.arange(10_000.0), y, bins=1000)
    assert np.isnan(ye).any() and np.nanmax(ye) == 1.0
