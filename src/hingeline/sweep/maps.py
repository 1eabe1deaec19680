"""Envelope maps of a sweep table, and the failure summary the CLI prints."""

from __future__ import annotations

import os
import threading
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..surfaces import SURFACE_IDS
from .storage import STATUS_OK

if TYPE_CHECKING:
    import pandas as pd


def envelope_figures(table: pd.DataFrame, out_dir, quantity: str = "force_peak_N") -> list[Path]:
    """Contour maps of a per-surface peak over altitude × Mach, one figure per script × architecture.

    Points are reduced to the maximum over any other input (nz, roll rate, …) at each
    (alt, Mach), i.e. the envelope of the peak. Failed points are shown as crosses and
    excluded from the contours. With fewer than 3 non-collinear points the map is a
    labelled scatter instead of contours.

    Returns
    -------
    list of Path
        ``DIR/envelope_<script>_<architecture>.png``.
    """
    if table.empty:
        return []
    return [envelope_figure(sub, script, arch, out_dir, quantity)
            for (script, arch), sub in table.groupby(["script", "architecture"], sort=False)]


def envelope_figure(sub: pd.DataFrame, script: str, arch: str, out_dir,
                    quantity: str = "force_peak_N") -> Path:
    """The map of one script × architecture (its rows of the sweep table), written atomically.

    Drawn on a bare :class:`matplotlib.figure.Figure` (no pyplot state), so a background
    thread may draw while the sweep goes on.
    """
    from matplotlib.figure import Figure
    from matplotlib.tri import Triangulation

    unit, scale = ("kN", 1e-3) if quantity.endswith("_N") else ("kN·m", 1e-3) if quantity.endswith("_Nm") else ("", 1.0)
    ok = sub[sub["status"] == STATUS_OK]
    bad = sub[sub["status"] != STATUS_OK]
    fig = Figure(figsize=(16, 7.5))
    axes = fig.subplots(2, 4)
    # a fixed layout: constrained_layout costs seconds per figure with 7 colour bars
    fig.subplots_adjust(left=0.05, right=0.97, bottom=0.08, top=0.95, wspace=0.35, hspace=0.35)
    for ax, sid in zip(axes.flat, SURFACE_IDS, strict=False):
        col = f"{sid}.{quantity}"
        g = ok.groupby(["mach", "alt_m"], sort=True)[col].max().reset_index().dropna()
        x, y, z = g["mach"].to_numpy(), g["alt_m"].to_numpy() / 1000.0, np.abs(g[col].to_numpy()) * scale
        drawn = False
        if len(g) >= 3 and np.ptp(x) > 0 and np.ptp(y) > 0:
            try:
                tri = Triangulation(x, y)
                cs = ax.tricontourf(tri, z, levels=12, cmap="viridis")
                fig.colorbar(cs, ax=ax, label=unit)
                ax.plot(x, y, "k.", ms=3)
                drawn = True
            except (ValueError, RuntimeError):
                drawn = False
        if not drawn and len(g):
            sc = ax.scatter(x, y, c=z, cmap="viridis", s=60)
            fig.colorbar(sc, ax=ax, label=unit)
            for xi, yi, zi in zip(x, y, z, strict=True):
                ax.annotate(f"{zi:.1f}", (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=8)
        if len(bad):
            ax.plot(bad["mach"], bad["alt_m"] / 1000.0, "rx", ms=7, label="failed")
        ax.set_title(sid)
        ax.set_xlabel("Mach")
        ax.set_ylabel("altitude [km]")
    ax = axes.flat[-1]
    ax.axis("off")
    ax.text(0.0, 0.9, f"script: {script}\narchitecture: {arch}\npeak |{quantity}| [{unit}]\n"
            f"points: {len(sub)} ({len(bad)} failed, x)", va="top", fontsize=11)
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in f"{script}_{arch}")
    p = Path(out_dir) / f"envelope_{safe}.png"
    tmp = p.with_name(f".{p.name}.{os.getpid()}.{threading.get_ident()}.tmp.png")
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, p)
    return p


class BackgroundFigures:
    """Envelope maps drawn by one background thread while the sweep goes on.

    With workers flying, this process mostly waits for results: each script ×
    architecture's map is drawn as soon as its last flight is in (:meth:`draw`), off the
    sweep's critical path; :meth:`close` waits for them and returns the failures (a figure
    must never lose a sweep's results).
    """

    def __init__(self, out_dir, quantity: str = "force_peak_N"):
        from concurrent.futures import ThreadPoolExecutor

        self._out = Path(out_dir)
        self._quantity = quantity
        self._ex = ThreadPoolExecutor(max_workers=1, thread_name_prefix="hingeline-figures")
        self._futs = []

    def draw(self, sub: pd.DataFrame, script: str, arch: str) -> None:
        self._futs.append(self._ex.submit(envelope_figure, sub, script, arch, self._out, self._quantity))

    def close(self, wait: bool = True) -> list[BaseException]:
        """Wait for the figures (``wait=False``: drop those not started) and return the errors."""
        self._ex.shutdown(wait=wait, cancel_futures=not wait)
        return [f.exception() for f in self._futs if f.done() and not f.cancelled() and f.exception()]


def failure_summary(table: pd.DataFrame, limit: int = 10) -> str:
    """A few lines naming the failed flights and their reasons (empty if none failed)."""
    bad = table[table["status"] != STATUS_OK]
    if bad.empty:
        return ""
    lines = [f"{len(bad)} of {len(table)} flights failed:"]
    for _, r in bad.head(limit).iterrows():
        lines.append(f"  alt {r['alt_m']:g} m, Mach {r['mach']:g}, {r['script']}, {r['architecture']}: "
                     f"{r['status']}: {r['message']}")
    if len(bad) > limit:
        lines.append(f"  … and {len(bad) - limit} more (see sweep.parquet)")
    return "\n".join(lines)
