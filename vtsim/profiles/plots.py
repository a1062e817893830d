"""Figures of profiles (matplotlib imported lazily, Agg backend when there is no display)."""
from __future__ import annotations

import numpy as np


def _pyplot():
    from vtsim.plot.backend import pyplot

    return pyplot()


def plot_profile(profile, ax=None, n: int = 2000, **kwargs):
    """Plot ``profile`` (y, z in mm) on ``ax`` (new figure when None); returns the axes."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3))
    y = np.linspace(profile.y_min, profile.y_max, n)
    kwargs.setdefault("label", profile.name)
    ax.plot(y * 1e3, profile.height(y) * 1e3, **kwargs)
    ax.set_xlabel("y (mm, field side +)")
    ax.set_ylabel("z (mm, up)")
    ax.set_aspect("equal", adjustable="datalim")
    return ax
