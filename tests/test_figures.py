"""Figures: one colour per architecture everywhere, labelled panels, litres, rounded titles,
left-aligned table text and alt text in the report."""

from __future__ import annotations

import re

import matplotlib
import matplotlib.colors as mcolors
import numpy as np
import pandas as pd
import pytest
from tests.test_report import _log, doc_and_components  # noqa: F401  (fixture)

from hingeline.palette import arch_color
from hingeline.surfaces import SURFACE_IDS

matplotlib.use("Agg")


def _hex(c) -> str:
    return mcolors.to_hex(c)


@pytest.fixture
def saved_figures(monkeypatch):
    """Every figure a function saves, kept open for inspection."""
    from matplotlib.figure import Figure

    figs = []
    real = Figure.savefig

    def keep(self, *a, **k):
        figs.append(self)
        return real(self, *a, **k)

    monkeypatch.setattr(Figure, "savefig", keep)
    return figs


def test_validation_uses_the_architecture_colours(tmp_path, saved_figures):
    from hingeline.validate import run_validation

    run_validation(tmp_path, "canard-left")
    (fig,) = saved_figures
    ax = fig.axes[0]
    colors = {ln.get_label().split()[0].lower(): _hex(ln.get_color()) for ln in ax.lines
              if not ln.get_label().startswith("ideal")}
    assert colors == {t: arch_color(t) for t in ("sha", "ema", "eha")}
    # the title rounds the step (it printed 0.274889 mm)
    m = re.search(r"([\d.]+) mm step", ax.get_title())
    assert m and len(m.group(1).lstrip("0.").replace(".", "")) <= 3, ax.get_title()


def test_replay_comparison_colours_and_bay_temperature(tmp_path):
    from hingeline.replay_figure import FIGURE_SURFACES, comparison_fig

    logs = [_log(s) for s in (1.0, 2.0, 3.0)]
    curves = {"time_s": logs[0]["time_s"].to_numpy(), "T_bay_K": logs[0]["T_bay_K"].to_numpy(),
              "designs": [np.column_stack([lg[f"{sid}.temperature_K"] for sid in FIGURE_SURFACES]
                                          + [lg["supply.shaft_power_W"]]) for lg in logs]}
    fig = comparison_fig(curves, ["ema", "eha", "eha+opt2"], ["ema", "eha", "eha"])
    temp_axes, power_ax = fig.axes[:-1], fig.axes[-1]
    for ax in temp_axes:
        lines = {ln.get_label(): ln for ln in ax.lines}
        assert _hex(lines["ema"].get_color()) == arch_color("ema")
        assert _hex(lines["eha"].get_color()) == _hex(lines["eha+opt2"].get_color()) == arch_color("eha")
        assert lines["eha"].get_linestyle() != lines["eha+opt2"].get_linestyle()
        # the bay temperature is drawn in every temperature panel (legend entry once)
        bay = [ln for ln in ax.lines if ln.get_linestyle() == ":"]
        assert len(bay) == 1 and np.allclose(bay[0].get_ydata(), 280.0 - 273.15)
    assert len(power_ax.lines) == 3


def test_report_figures_are_labelled(doc_and_components):  # noqa: F811
    from hingeline.report import fig_categories, fig_mission, fig_sweep_loads, totals_frame

    doc, comps, _ = doc_and_components
    fig = fig_categories(totals_frame(doc))
    assert fig.axes[1].get_ylabel() == "volume [L]"
    # the volume bars are litres: the stacked total equals the sizing's volume × 1000
    tot = totals_frame(doc)
    v_sha = float(tot[(tot.architecture == "sha") & (tot.category == "total")]["volume_m3"].iloc[0])
    tops = [t for t in fig.axes[1].texts]
    assert float(tops[0].get_text()) == pytest.approx(v_sha * 1e3, abs=0.6)
    fig = fig_mission({"sha": _log(1.0), "ema": _log(2.0)})
    titles = [a.get_title() for a in fig.axes]
    assert any("deflection" in t and "sha" in t for t in titles)
    assert any("load" in t and "sha" in t for t in titles)
    sweep = pd.DataFrame({"status": ["ok"] * 2, "alt_m": [300.0] * 2, "mach": [0.9] * 2,
                          "direction": [1.0, -1.0],
                          **{f"{s}.force_peak_N": [5e4, 6e4] for s in SURFACE_IDS}})
    labels = [t.get_text() for t in fig_sweep_loads(sweep).axes[0].get_xticklabels()]
    assert labels == ["0.3 km M0.9, right first", "0.3 km M0.9, left first"]


def test_report_tables_align_text_left_and_images_have_alt_text(doc_and_components):  # noqa: F811
    from hingeline.report import build_html

    doc, comps, _ = doc_and_components
    text = build_html(doc, comps, mission_logs={"sha": _log(1.0), "ema": _log(2.0)})
    imgs = re.findall(r"<img[^>]*>", text)
    assert imgs and all(re.search(r"alt='[^']{20,}'", i) for i in imgs)
    css = re.search(r"<style>(.*?)</style>", text, re.S).group(1)
    assert "td,th{border:1px solid #ccc;padding:3px 6px;text-align:left}" in css and "td.n{text-align:right}" in css
    # a text cell is plain (left), a number cell is class n (right)
    assert "<td>sha</td>" in text and re.search(r"<td class='n'>[\d.]+</td>", text)
