"""The one place where vtsim picks matplotlib's backend (matplotlib is imported lazily, on the first figure).

matplotlib left to itself picks a backend by probing the GUI toolkits of the machine, about a second on the first
figure of a process (measured: 1.06 s here, against 0.8 s for importing pyplot itself). vtsim asks which backend
was chosen without making matplotlib pick: a backend named by the user (``MPLBACKEND``, a ``matplotlibrc``,
``matplotlib.use``, Jupyter's inline backend) is kept; otherwise figures that are only written to files go
through the non-interactive Agg, and figures handed back to the caller do too where there is no display.
"""
from __future__ import annotations

import os

#: Backends that draw into files (or into a notebook) without a window.
FILE_BACKENDS = ("agg", "pdf", "svg", "ps", "cairo", "pgf", "module://matplotlib_inline.backend_inline")


def chosen_backend():
    """The backend named so far, in lower case, or None while matplotlib is still to pick one itself (asked
    without making it pick)."""
    import matplotlib

    # a private accessor of matplotlib's (3.5 and later), the only way to ask without resolving the automatic
    # choice; without it, the resolved name
    ask = getattr(matplotlib.rcParams, "_get_backend_or_none", None)
    name = ask() if ask is not None else matplotlib.get_backend()
    return None if name is None else str(name).lower()


def has_display() -> bool:
    """True where a window could open (an X or Wayland display, or Windows)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or os.name == "nt")


def pyplot(files_only: bool = False):
    """``matplotlib.pyplot``, on Agg unless a backend was named, or a display is there for figures that are
    returned (``files_only`` False).

    Parameters
    ----------
    files_only : bool
        The figures are only saved and closed: Agg unless a file or notebook backend was
        named, whatever the display.
    """
    import matplotlib

    name = chosen_backend()
    if name not in FILE_BACKENDS and (files_only or not has_display()):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
