"""The comparison figure of a replay through several designs: actuator temperatures and
shaft power against time, one colour per architecture.

Apart from :mod:`hingeline.replay` so that a helper process can import matplotlib and lay
out the panels (:func:`start_drawing`) before the replay's own imports (numba, Arrow) —
``hingeline replay`` starts it first thing, on the core its imports leave idle, so that it
is done before the replay's workers need both cores.
"""

from __future__ import annotations

from pathlib import Path

#: Surfaces whose temperatures the figure draws (one panel each; shaft power below).
FIGURE_SURFACES = ("canard-left", "elevon-inner-left", "elevon-outer-left", "rudder")


def start_drawing():
    """A :func:`hingeline.forked.helper` that lays out the figure now and draws it when sent
    ``(curves, labels, path, architectures)``."""
    from .forked import helper

    return helper(comparison_axes, finish_comparison)


def comparison_fig(curves, labels, architectures=None):
    """The comparison figure: one colour per architecture (as in the report and validate),
    a second design of the same architecture dashed; the bay temperature dotted in every
    temperature panel (labelled once).

    A bare :class:`matplotlib.figure.Figure` with a fixed layout: pyplot's import and the
    constrained layout were most of a four-design replay's figure time (≈ 0.9 s of 1.5 s).
    """
    return plot_comparison(comparison_axes(), curves, labels, architectures)


def comparison_axes():
    """The comparison figure without its curves: matplotlib's import, the panels and their
    labels — what can be built before the curves exist (while the designs replay)."""
    from matplotlib.figure import Figure

    show = FIGURE_SURFACES
    fig = Figure(figsize=(10, 2.2 * (len(show) + 1)))
    axes = fig.subplots(len(show) + 1, 1, sharex=True)
    fig.subplots_adjust(left=0.11, right=0.98, bottom=0.045, top=0.965, hspace=0.12)
    for ax, sid in zip(axes, show, strict=False):
        ax.set_ylabel(f"{sid}\n[°C]")
        ax.grid(alpha=0.3)
    axes[-1].set_ylabel("shaft power\n[kW]")
    axes[-1].grid(alpha=0.3)
    axes[-1].set_xlabel("time [min]")
    axes[0].set_title("replay: actuator temperatures (bay temperature dotted in each panel) and shaft power")
    return fig, axes


def plot_comparison(fig_axes, curves, labels, architectures=None):
    """Draw the designs' curves (``curves`` as :func:`hingeline.replay._replay_all` returns
    them) into the panels of :func:`comparison_axes`."""
    from .palette import arch_color

    fig, axes = fig_axes
    tm = curves["time_s"] / 60.0
    names = list(architectures) if architectures is not None else list(labels)
    seen: dict[str, int] = {}
    for k, (c, lab, name) in enumerate(zip(curves["designs"], labels, names, strict=True)):
        color = arch_color(name, k)
        style = ("-", "--", "-.", (0, (5, 1, 1, 1)))[seen.get(color, 0) % 4]
        seen[color] = seen.get(color, 0) + 1
        for i, ax in enumerate(axes[:-1]):
            ax.plot(tm, c[:, i] - 273.15, ls=style, color=color, label=lab)
        axes[-1].plot(tm, c[:, -1] / 1e3, ls=style, color=color, label=lab)
    if curves["designs"]:
        for i, ax in enumerate(axes[:-1]):
            ax.plot(tm, curves["T_bay_K"] - 273.15, "k:", label="bay" if i == 0 else None)
    axes[0].legend(loc="best", fontsize=8)
    return fig


def finish_comparison(fig_axes, job) -> Path:
    """Draw ``job`` = (curves, labels, path, architectures) into :func:`comparison_axes`."""
    curves, labels, path, architectures = job
    return draw_comparison(curves, labels, path, architectures, fig_axes)


def draw_comparison(curves, labels, path, architectures=None, fig_axes=None) -> Path:
    """Draw the figure (into ``fig_axes`` of :func:`comparison_axes` when given) and write
    it atomically."""
    import os

    fig = plot_comparison(fig_axes or comparison_axes(), curves, labels, architectures)
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp.png")
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, p)
    return p
