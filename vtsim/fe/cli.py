"""Command-line hook: ``vtsim fe RESULTS --passages 5 [--by pressure|traction] [--out PATH] [--plots DIR]``.

:func:`register` adds the sub-command to the argument parser of ``vtsim`` (vtsim/cli.py); :func:`run` executes it.
"""
from __future__ import annotations

import sys
from pathlib import Path


def register(subparsers):
    """Add the ``fe`` sub-command to an ``argparse`` sub-parser collection; returns the new parser."""
    p = subparsers.add_parser(
        "fe", help="2D FE rail section under the worst contact of a run: accumulated strain, Jiang-Sehitoglu",
        description=("Pick the contact with the largest pressure or traction from a Results file, move its patch "
                     "distributions over a plane-strain rail section for several wheel passages with a Chaboche "
                     "material, and write accumulated strain and the Jiang-Sehitoglu parameter."))
    p.add_argument("results", metavar="RESULTS",
                   help="results file (.h5, or .npz of earlier versions) with stored contact patches")
    p.add_argument("--passages", type=int, default=5, help="number of wheel passages (default 5)")
    p.add_argument("--by", choices=("pressure", "traction"), default="pressure",
                   help="criterion for the worst contact (default pressure)")
    p.add_argument("--out", default=None, help="output .npz (default: RESULTS stem + '_fe.npz')")
    p.add_argument("--plots", default=None, metavar="DIR", help="write PNG figures into DIR")
    p.add_argument("--material", default="r260_representative", help="material parameter set name")
    p.add_argument("--element-size", type=float, default=0.5e-3, help="element size under the load (m)")
    p.add_argument("--mode", choices=("auto", "sequence", "frozen"), default="auto",
                   help="load history: the saved patch sequence, or the worst patch moved over the surface")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    """Run the ``fe`` sub-command; returns the process exit code (0 success, 2 bad input)."""
    from vtsim.fe.loads import loads_from_results, select_worst_contact
    from vtsim.fe.model import RailSection2D
    from vtsim.results import Results

    try:
        results = Results.load(args.results)
        k, j = select_worst_contact(results, by=args.by)
        model = RailSection2D(material=args.material, element_size=args.element_size)
        centre = model.mesh.xs[0] + 0.5 * model.length
        sequence = loads_from_results(results, contact=j, k=k, mode=args.mode, centre=centre)
        if args.passages < 1:
            raise ValueError(f"--passages={args.passages}: expected >= 1")
    except (ValueError, FileNotFoundError, IndexError) as exc:
        print(f"vtsim fe: {exc}", file=sys.stderr)
        return 2
    labels = results.patch_labels
    label = labels[j] if j < len(labels) else str(j)
    print(f"worst contact by {args.by}: saved patch step {k}, contact {label}; half-width "
          f"{sequence.half_width * 1e3:.2f} mm, {model.elements_per_half_width(sequence.half_width):.1f} elements "
          f"per half-width, {sequence.n_steps} load steps per passage")
    result = model.run_passages(sequence, args.passages, verbose=True)
    result.metadata.update({"results_file": str(args.results), "saved_patch_step": k, "contact": label,
                            "by": args.by})
    out = Path(args.out) if args.out else Path(args.results).with_name(Path(args.results).stem + "_fe.npz")
    path = result.save(out)
    pmax = result.accumulated_plastic_strain.max(axis=1)
    print("max accumulated plastic strain per passage: " + ", ".join(f"{v:.3e}" for v in pmax))
    if result.fatigue_parameter is not None:
        print(f"max Jiang-Sehitoglu parameter: {result.fatigue_parameter.max() / 1e6:.3f} MJ/m^3 "
              f"(c_J = {model.material.c_J})")
    print(f"written {path}")
    if args.plots:
        from vtsim.fe.plots import save_plots
        for p in save_plots(result, args.plots):
            print(f"figure {p}")
    return 0


__all__ = ["register", "run"]
