"""The Exudyn engine: the only package of vtsim that imports exudyn.

:func:`build_and_run` assembles a vehicle on its track (:mod:`vtsim.engine.assemble`), integrates it
(:mod:`vtsim.engine.model`) and returns the recorded channels; :mod:`vtsim.engine.wheel_rail` is the wheel–rail
element (pure numpy).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtsim.engine.assemble import Assembly, assemble
from vtsim.engine.model import FailureLimits, SolverSettings


@dataclass
class Outcome:
    """What a run produced: channels and how it ended."""

    time: np.ndarray
    channels: dict
    units: dict
    labels: dict
    patches: dict
    status: str
    message: str
    wall_time: float
    element_time: float
    evaluations: int
    static_wheel_load: np.ndarray
    assembly: Assembly
    #: cost of one evaluation of Exudyn's right-hand side by part, where asked
    #: (:func:`vtsim.engine.diagnostics.right_hand_side_cost`)
    evaluation_cost: dict | None = None


def build_and_run(topology, layout, table, contact_model, speed, *, duration, solver=None, progress=None,
                  evaluation_cost: bool = False, **kw):
    """Assemble (see :func:`vtsim.engine.assemble.assemble` for the keywords) and integrate for ``duration`` s;
    with ``evaluation_cost`` (rigid track), time one evaluation by part at the last state
    (:func:`vtsim.engine.diagnostics.right_hand_side_cost`) unless the run diverged."""
    solver = solver or SolverSettings()
    asm = assemble(topology, layout, table, contact_model, speed, solver=solver, duration=duration, **kw)
    if evaluation_cost and asm.model.track is not None:  # said before the run, not after it
        raise ValueError("evaluation_cost: measured on rigid track only (this run is on flexible track)")
    status, message = asm.model.run(duration, solver, progress=progress)
    cost = None
    if evaluation_cost and status != "diverged":
        from vtsim.engine.diagnostics import right_hand_side_cost

        cost = right_hand_side_cost(asm.model)
    time, channels, units, labels, patches = asm.recorder.channels(asm.slot_labels)
    _track_channels(asm.model, len(time), channels, units)
    if asm.model.loads.traction is not None:
        asm.model.loads.traction.channels(len(time), channels, units, labels)
    if asm.model.energy is not None:
        asm.model.energy.channels(len(time), channels, units)
    return Outcome(time, channels, units, labels, patches, status, message, asm.model.wall_time,
                   asm.model.element_time, asm.model.evaluations, asm.statics.wheel_load, asm, cost)


def _unit(name: str) -> str:
    if "force" in name:
        return "N"
    if "roll" in name:
        return "rad"
    if "acceleration" in name:
        return "m/s^2"
    if "velocity" in name:
        return "m/s"
    return "m"


def _track_channels(model, n: int, channels: dict, units: dict) -> None:
    """Add the flexible track's ``track.*`` channels (one column per wheel) recorded with the samples."""
    samples = model.track_samples[:n]
    if model.track is None or not samples:
        return
    stacked = np.array(samples)                                 # (samples, channels, wheels)
    for k, name in enumerate(model.track.structure.channel_names()):
        values = stacked[:, k]
        if len(values) < n:  # a run stopped at a sample the track did not record: the last value repeats
            values = np.concatenate([values, np.repeat(values[-1:], n - len(values), axis=0)])
        channels[f"track.{name}"] = values
        units[f"track.{name}"] = _unit(name)


__all__ = ["Assembly", "FailureLimits", "Outcome", "SolverSettings", "assemble", "build_and_run"]
