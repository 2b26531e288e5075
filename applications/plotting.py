"""Figures of the demos (Sec. VI): two panels per demo, saved as .png, .svg or .pdf.

Each demo's entry (:class:`~viewinv.applications.demos.Demo`) names its
drawing function here, ``draw_train``, ``draw_runway`` or
``draw_interstellar``; :func:`plot_run` checks the path, draws the run with
that function on a one-by-two grid of axes and saves it.  Importing this
module never imports matplotlib: :func:`require_pyplot` does, when a figure
is drawn, so the demos run and print their tables without it.  The errors
here name no command-line flag; ``viewinv demo --plot`` adds that wording.

Units as in the demos: metres for the train and the runway; parsecs,
astronomical units and arcseconds for the interstellar probe.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from viewinv.errors import OptionalDependencyError
from viewinv.numeric._validate import refuse

if TYPE_CHECKING:  # the demos import this module, not the other way round
    from viewinv.applications.demos import DemoRun, Fix

__all__ = [
    "PLOT_INSTALL",
    "PLOT_SUFFIXES",
    "SECTION_XLABEL",
    "check_plot_path",
    "draw_interstellar",
    "draw_runway",
    "draw_train",
    "figure_path_problem",
    "label_cuts",
    "plot_run",
    "require_pyplot",
    "suffixes_text",
]

PLOT_SUFFIXES = (".png", ".svg", ".pdf")
"""File types a figure can be saved as (any letter case)."""

PLOT_INSTALL = "pip install 'viewinv[plot]'"
"""How to install matplotlib, the figures' optional dependency."""

FIGURE_SIZE = (11, 4.2)
"""Width and height of a demo's two-panel figure, inches."""


def suffixes_text() -> str:
    """The figure types in words.

    Examples
    --------
    >>> suffixes_text()
    '.png, .svg or .pdf'
    """
    return f"{', '.join(PLOT_SUFFIXES[:-1])} or {PLOT_SUFFIXES[-1]}"


def require_pyplot():
    """``matplotlib.pyplot`` on the Agg backend, or an :class:`OptionalDependencyError`.

    The error says ``matplotlib is required for plots: pip install 'viewinv[plot]'``.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise OptionalDependencyError(f"matplotlib is required for plots: {PLOT_INSTALL}") from None
    return plt


def figure_path_problem(path) -> str | None:
    """What is wrong with ``path`` as where to save a figure, or None.

    Its suffix must be a known type (:data:`PLOT_SUFFIXES`), it must name a
    file (not a directory) in an existing directory that may be written, so
    that a bad path is refused before any work is done rather than after the
    demo has run.  Messages quote the path as given.

    Examples
    --------
    >>> figure_path_problem("runway.gif")
    "must end in .png, .svg or .pdf, got 'runway.gif'"
    >>> figure_path_problem("/nonexistent/dir/x.png")
    "must be in an existing directory, got '/nonexistent/dir/x.png'"
    >>> figure_path_problem("runway.SVG") is None
    True
    """
    if not isinstance(path, (str, os.PathLike)):
        return f"must be a file path, got {path!r}"
    text = os.fspath(path)
    shown = repr(text)
    resolved = Path(text)
    if text.endswith((os.sep, "/")) or resolved.is_dir():
        return f"must name a file, not a directory, got {shown}"
    if resolved.suffix.lower() not in PLOT_SUFFIXES:
        return f"must end in {suffixes_text()}, got {shown}"
    parent = resolved.absolute().parent
    if not parent.is_dir():
        return f"must be in an existing directory, got {shown}"
    if not os.access(parent, os.W_OK):
        return f"must be in a directory that may be written, got {shown}"
    return None


def check_plot_path(path) -> None:
    """Refuse a figure path that :func:`figure_path_problem` finds wrong.

    Examples
    --------
    >>> check_plot_path("runway.SVG")
    >>> check_plot_path("runway.gif")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: a figure path must end in .png, .svg or .pdf, got 'runway.gif'
    """
    refuse("a figure path", figure_path_problem(path))


def plot_run(run: DemoRun, draw: Callable, path, dpi: int = 90) -> None:
    """Draw ``run`` with its demo's ``draw(run, fig, axes)`` on two panels and save it to ``path``.

    Parameters
    ----------
    run : DemoRun
    draw : callable
        The demo's drawing function (its entry's ``plot``), given the run,
        the figure and its two axes.
    path : path
        Where to save; its suffix is the file type (:data:`PLOT_SUFFIXES`).
    dpi : int
        Resolution of a .png, dots per inch.
    """
    check_plot_path(path)
    plt = require_pyplot()
    fig, axes = plt.subplots(1, 2, figsize=FIGURE_SIZE)
    draw(run, fig, axes)
    fig.tight_layout()
    try:
        fig.savefig(path, dpi=dpi)
    finally:
        plt.close(fig)


def _section_basis(line) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors across a level line: to its left, and up (perpendicular to it)."""
    k = line.direction
    left = np.cross([0.0, 0.0, 1.0], k)
    left /= np.linalg.norm(left)
    return left, np.cross(k, left)


SECTION_XLABEL = "across the line [m]: < 0 left, > 0 right (facing along the line)"
"""Axis label across the line, with its sign convention (facing along the line's direction)."""


def _plot_section(ax, fix: Fix, title: str, aspect="equal") -> None:
    """The catalog seen along the line, with each bearing's line-of-sight plane as a ray.

    Every plane through the line cuts this cross-section in a ray from the
    line (the + at the origin); its direction is the clocking angle (Eq. 24)
    up to a fixed rotation.  The view is the observer's, facing along the
    line's direction: its left is on the left (negative across-coordinate).  Scaling one axis keeps rays through the origin
    rays, so ``aspect=None`` may exaggerate heights.
    """
    scene = fix.scene
    left, up = _section_basis(scene.line)
    q = scene.catalog - scene.line.origin
    x, y = -(q @ left), q @ up  # facing along the line: right of it is +x
    reach = 1.1 * max(np.abs(x).max(), np.abs(y).max())
    kinds = np.array(scene.kinds)
    for kind, style in (("edge light", dict(c="0.5", s=14)), ("beacon", dict(c="C0", s=18))):
        rows = kinds == kind
        if rows.any():
            ax.scatter(x[rows], y[rows], label=f"catalog {kind}s", zorder=3, **style)
    bx, by = -(scene.bearings @ left), scene.bearings @ up
    norm = np.hypot(bx, by)
    for i in range(len(scene.bearings)):
        colour = "C3" if scene.truth[i] < 0 else "C2"
        ax.plot(
            [0, reach * bx[i] / norm[i]],
            [0, reach * by[i] / norm[i]],
            color=colour,
            lw=0.7,
            alpha=0.7,
            zorder=1,
        )
    ax.plot([], [], color="C2", lw=0.8, label="planes of the measured bearings")
    ax.plot([], [], color="C3", lw=0.8, label="spurious detections")
    ax.plot(0, 0, "k+", ms=12, mew=2, zorder=4)
    if aspect:
        ax.set_aspect(aspect)
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_xlabel(SECTION_XLABEL)
    ax.set_ylabel("above the line [m]")
    ax.set_title(title, fontsize=10)
    # below the panel: the rays of the planes reach every corner of it
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)


def draw_train(run: DemoRun, fig, axes) -> None:
    """The train demo: beacons on their poles, identified or not, and the view along the track."""
    fix = run.fixes[0]
    scene, r = fix.scene, fix.result
    ax = axes[0]
    left, _ = _section_basis(scene.line)
    along = scene.line.position_of(scene.catalog)
    height = scene.catalog[:, 2]
    on_left = (scene.catalog - scene.line.origin) @ left > 0
    for pole in np.unique(np.round(along, 6)):
        ax.plot([pole, pole], [0, 12.5], color="0.85", lw=2, zorder=0)
    for side, marker in ((on_left, "o"), (~on_left, "s")):
        ax.scatter(along[side], height[side], c="0.7", s=14, marker=marker)
    right = scene.truth[r.observations] == r.catalog_index
    ok, bad = r.catalog_index[right], r.catalog_index[~right]
    ax.scatter(along[ok], height[ok], c="C2", s=22, label="identified")
    if bad.size:
        ax.scatter(along[bad], height[bad], c="C3", marker="x", s=30, label="matched wrongly")
    ax.scatter([], [], c="0.7", s=14, marker="o", label="left-side beacons")
    ax.scatter([], [], c="0.7", s=14, marker="s", label="right-side beacons")
    ax.plot(scene.position, 0, "k^", ms=10, label=f"truth {scene.position:.2f} m")
    if r.located:
        ax.plot(
            r.position,
            0,
            "v",
            color="C2" if not bad.size else "C3",
            ms=10,
            label=f"estimate {r.position:.2f} ± {r.sigma:.2f} m",
        )
    ax.set_xlabel("along the track [m]")
    ax.set_ylabel("height above the rails [m]")
    ax.set_ylim(-1.0, 16.0)
    ax.set_title("Train: beacons at chosen heights on poles", fontsize=10)
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    _plot_section(axes[1], fix, "Seen along the track: every beacon on its own plane")


def draw_runway(run: DemoRun, fig, axes) -> None:
    """The runway demo: plan of lights, beacons and both fixes, and the view along the runway."""
    good, lights = run.fixes
    ax = axes[0]
    sc = good.scene
    kinds = np.array(sc.kinds)
    ax.scatter(*sc.catalog[kinds == "edge light", :2].T, c="0.6", s=5, label="edge lights")
    ax.scatter(*sc.catalog[kinds == "beacon", :2].T, c="C0", s=40, marker="*", label="beacons")
    ax.plot(sc.position, 0, "k^", ms=9, label=f"truth {sc.position:.1f} m")
    for fix, colour in ((good, "C2"), (lights, "C3")):
        if fix.result.located:
            ax.plot(
                fix.result.position,
                0,
                "v",
                color=colour,
                ms=9,
                label=f"{fix.label}: {fix.result.position:.1f} m",
            )
        elif fix.result.verdict == "ambiguous":
            positions = [h.position for h in fix.result.hypotheses]
            ax.plot(
                positions,
                np.zeros(len(positions)),
                "v",
                mfc="none",
                color=colour,
                ms=9,
                label=f"{fix.label}: ambiguous, e.g. {positions[0]:.0f} or {positions[1]:.0f} m",
            )
    ax.set_xlabel("along the runway [m]")
    ax.set_ylabel("across the runway [m]: > 0 left")
    ax.set_title("Runway: edge lights alone are ambiguous (aliased)", fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_ylim(-200, 300)
    _plot_section(axes[1], good, "Seen along the runway: one plane per row of lights", aspect=None)
    axes[1].set_ylim(-30, 30)
    axes[1].set_ylabel("above the line [m] (scale exaggerated)")


def label_cuts(ax, cuts, x, y, fontsize: float = 7) -> None:
    """Label each point ``(x, y)`` of a curve by its magnitude cut (``None``: all stars).

    The labels alternate below-right and above-left of the curve, so that
    neighbouring cuts' labels cannot overlap.
    """
    for k, (cut, xk, yk) in enumerate(zip(cuts, x, y, strict=True)):
        below = k % 2 == 0
        ax.annotate(
            "all" if cut is None else f"Hp ≤ {cut:g}",
            (xk, yk),
            fontsize=fontsize,
            textcoords="offset points",
            xytext=(6, -11) if below else (-6, 5),
            ha="left" if below else "right",
        )


def draw_interstellar(run: DemoRun, fig, axes) -> None:
    """The interstellar demo: ambiguity against catalog size (with the curve), and each star's shift."""
    fix = run.fixes[0]
    ax = axes[0]
    if run.ambiguity:
        cuts = [c for c, *_ in run.ambiguity]
        n = np.array([row[1] for row in run.ambiguity])
        measured = np.array([row[2] for row in run.ambiguity])
        predicted = np.array([row[3] for row in run.ambiguity])
        floor = 1e-4  # no wrong candidate at all is drawn here
        ax.loglog(n, predicted - 1, "k-", lw=1, label="predicted: N·2h/2π")
        ax.loglog(n, np.maximum(measured - 1, floor), "C0o", label="measured (Hipparcos)")
        label_cuts(ax, cuts, n, np.maximum(measured - 1, floor), fontsize=7)
        ax.set_xlabel("catalog size N (stars, by magnitude cut)")
        ax.set_ylabel("wrong candidates per bearing")
        ax.set_title("Ambiguity grows with the catalog; magnitude cuts help", fontsize=10)
        ax.legend(fontsize=8)
    else:
        ax.set_axis_off()
    ax = axes[1]
    sc, r = fix.scene, fix.result
    stars = run.stars
    seen = r.catalog_index
    p = sc.catalog[seen]
    to_star = p - sc.observer
    cosang = np.einsum("ij,ij->i", to_star, p) / (
        np.linalg.norm(to_star, axis=1) * np.linalg.norm(p, axis=1)
    )
    shift = np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0))) * 3600.0
    ax.loglog(
        stars.distance[seen],
        np.maximum(shift, 1e-3),
        ".",
        ms=2,
        color="C0",
        label="identified stars",
    )
    ax.axhline(np.degrees(sc.sigma) * 3600.0, color="C3", lw=1, label="bearing noise")
    ax.set_xlabel("distance of the star [pc]")
    ax.set_ylabel("apparent shift seen from the probe [arcsec]")
    k = run.scale
    ax.set_title(
        f"Only near stars see the probe move: {k * r.position:.1f} ± "
        f"{k * r.sigma:.2f} au (truth {k * sc.position:.0f})",
        fontsize=10,
    )
    ax.legend(fontsize=8, loc="upper right", markerscale=4)
