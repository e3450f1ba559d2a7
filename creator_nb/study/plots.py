"""Study figures with matplotlib: the CREATOR and MagicToon bar charts.

Every function takes a tidy summary table and returns the :class:`matplotlib.axes.Axes`
it drew on.  Means that a paper does not print (NaN) are drawn as an empty dashed
bar marked "n/p" (not printed), and a known range without a mean (``lo``/``hi``
only) as a hatched floating bar, so a partial reproduction never looks complete.

Simulated bars can carry what the paper prints (``printed=``, a table of the printed
values): each printed value is a black diamond on its bar, and a bar with no printed
value is hatched and lighter ("simulated, not printed"), so every figure says which of
its numbers come from the paper.

- :func:`plot_tlx_means`: TLX mean per dimension and task (CREATOR Fig. 12, MagicToon Fig. 13).
- :func:`plot_sus_items`: SUS item means (CREATOR Fig. 13).
- :func:`plot_votes`: vote shares of choice questions by group (MagicToon Fig. 14).
- :func:`plot_ranking_scores`: mean ranking scores (MagicToon Fig. 15).
- :func:`plot_first_rank_shares`: first-rank shares by group (MagicToon Fig. 16).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
import pandas as pd

from creator_nb.errors import StudyDataError
from creator_nb.study.instruments import MAGICTOON_SYSTEMS, SUS_COLUMNS, SUS_ITEMS, TLX_DIMENSIONS, TLX_LABELS

__all__ = ["plot_tlx_means", "plot_sus_items", "plot_votes", "plot_ranking_scores", "plot_first_rank_shares"]


def _need(df: pd.DataFrame, cols, what: str):
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise StudyDataError(f"The {what} table lacks column(s) {', '.join(map(repr, missing))}.",
                             hint=f"Columns are: {', '.join(map(str, df.columns))}.")


def _order(values) -> list:
    """Distinct values in first-seen order, MagicToon's systems first in a fixed order (stable colours)."""
    seen = list(dict.fromkeys(values))
    return [v for v in MAGICTOON_SYSTEMS if v in seen] + [v for v in seen if v not in MAGICTOON_SYSTEMS]


PRINTED_LABEL = "printed in the paper"
SIMULATED_ONLY_LABEL = "simulated, not printed"


def _printed_lookup(printed, x, hue, value):
    """``printed`` (a table with the x and hue columns and ``value``, NaN = not printed) as a dict."""
    if printed is None:
        return None
    _need(printed, [x, hue, value], "printed values")
    return {(a, b): float(v) for a, b, v in printed[[x, hue, value]].itertuples(index=False) if pd.notna(v)}


def _printed_legend(lookup) -> list:
    """Legend entries for the 'printed' diamond and the 'not printed' hatch (none without ``printed``)."""
    if lookup is None:
        return []
    return [Line2D([], [], marker="D", ls="none", color="black", ms=5, label=PRINTED_LABEL),
            Patch(facecolor="0.85", edgecolor="0.5", hatch="///", label=SIMULATED_ONLY_LABEL)]


def _legend(ax, extra=(), **kw):
    handles, labels = ax.get_legend_handles_labels()
    extra = list(extra)
    return ax.legend(handles + extra, labels + [h.get_label() for h in extra], **kw)


def _grouped_bars(ax, data, x, hue, value, *, x_order=None, hue_order=None, x_labels=None,
                  hue_labels=None, lo="ci_low", hi="ci_high", percent=False, annotate=False, printed=None):
    """Bars of ``value`` at each ``x`` (one per ``hue``) with error bars from lo/hi.

    ``printed``: dict (x, hue) -> the paper's value (same units as ``value``), or None.
    """
    x_order = list(dict.fromkeys(data[x])) if x_order is None else list(x_order)
    hue_order = _order(data[hue]) if hue_order is None else list(hue_order)
    width = 0.8 / len(hue_order)
    colors = plt.get_cmap("tab10").colors
    scale = 100.0 if percent else 1.0
    index = data.set_index([x, hue])
    for j, h in enumerate(hue_order):
        pos = np.arange(len(x_order)) - 0.4 + width * (j + 0.5)
        for i, xv in enumerate(x_order):
            if (xv, h) not in index.index:
                continue
            row = index.loc[(xv, h)]
            mean = float(row[value]) * scale
            low = float(row[lo]) * scale if lo in row and pd.notna(row[lo]) else np.nan
            high = float(row[hi]) * scale if hi in row and pd.notna(row[hi]) else np.nan
            # the legend shows a hue's solid bar where it has one (a hatched one means "not printed")
            solid_somewhere = printed is None or any((v, h) in printed for v in x_order)
            paper = None if printed is None else printed.get((xv, h))
            hatched = printed is not None and paper is None
            first = i == 0 if not solid_somewhere or printed is None else \
                xv == next(v for v in x_order if (v, h) in printed)
            label = (hue_labels or {}).get(h, h) if first else None
            c = colors[j % len(colors)]
            if np.isfinite(mean):
                if hatched:
                    ax.bar(pos[i], mean, width, color=c, label=label, alpha=0.45, hatch="///", edgecolor=c)
                else:
                    ax.bar(pos[i], mean, width, color=c, label=label, edgecolor="white")
                if paper is not None:
                    ax.plot(pos[i], paper * scale, "D", color="black", ms=4.5, zorder=5)
                if np.isfinite(low) and np.isfinite(high):
                    ax.errorbar(pos[i], mean, yerr=[[mean - low], [high - mean]], fmt="none",
                                ecolor="black", capsize=3, lw=1)
                if annotate:
                    ax.annotate(f"{mean:.0f}%" if percent else f"{mean:.2f}", (pos[i], mean),
                                ha="center", va="bottom", fontsize=7, xytext=(0, 2), textcoords="offset points")
            elif np.isfinite(low) and np.isfinite(high):
                ax.bar(pos[i], high - low, width, bottom=low, color=c, alpha=0.35, hatch="//",
                       edgecolor=c, label=label)
            else:
                ax.bar(pos[i], 0, width, color=c, label=label)  # keeps the legend entry
                ax.annotate("n/p", (pos[i], 0), ha="center", va="bottom", fontsize=7, color="0.4",
                            rotation=90, xytext=(0, 3), textcoords="offset points")
    ax.set_xticks(np.arange(len(x_order)))
    ax.set_xticklabels([(x_labels or {}).get(v, v) for v in x_order])
    ax.grid(axis="y", alpha=0.3)
    ax.set_axisbelow(True)
    return ax


def _axes(ax, size=(8, 4)):
    if ax is None:
        _, ax = plt.subplots(figsize=size, layout="constrained")
    return ax


def plot_tlx_means(summary: pd.DataFrame, *, ax=None, title: str = "Mean NASA-TLX ratings",
                   scale: tuple[float, float] | None = None, task_order=None, task_labels=None,
                   value: str = "mean", printed: pd.DataFrame | None = None):
    """Grouped bars: mean rating per TLX dimension, one bar per task.

    Parameters
    ----------
    summary : pandas.DataFrame
        Columns ``task``, ``dimension``, ``mean`` and optionally ``ci_low``/``ci_high``
        (from :func:`~creator_nb.study.stats.describe_items`); NaN means are drawn as "n/p".
    ax : matplotlib.axes.Axes, optional
    title : str
    scale : (low, high), optional
        y-axis limits, e.g. ``(1, 5)`` or ``(0, 100)``.
    task_order, task_labels : optional
        Order of the tasks and their display names.
    printed : pandas.DataFrame, optional
        The paper's means (``task``, ``dimension``, ``mean``; NaN = not printed), e.g.
        :func:`~creator_nb.study.paper_data.magictoon_tlx_means`: black diamonds, and the
        bars without a printed value hatched.

    Returns
    -------
    matplotlib.axes.Axes
    """
    _need(summary, ["task", "dimension", value], "TLX summary")
    ax = _axes(ax)
    dims = [d for d in TLX_DIMENSIONS if d in set(summary["dimension"])]
    lookup = _printed_lookup(printed, "dimension", "task", "mean")
    _grouped_bars(ax, summary, "dimension", "task", value, x_order=dims, hue_order=task_order,
                  x_labels={d: TLX_LABELS[d].replace(" ", "\n") for d in dims}, hue_labels=task_labels,
                  printed=lookup)
    if scale is not None:
        ax.set_ylim(min(0, scale[0]), scale[1] * 1.05)
    ax.set_ylabel("Mean rating" + (f" ({scale[0]:g}-{scale[1]:g})" if scale else ""))
    ax.set_xlabel("TLX dimension")
    ax.set_title(title)
    _legend(ax, _printed_legend(lookup), title="Task", fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return ax


def plot_sus_items(summary: pd.DataFrame, *, ax=None, title: str = "Mean SUS item ratings", items=SUS_ITEMS,
                   value: str = "mean"):
    """Horizontal bars: mean answer (1-5) of each SUS item, with confidence intervals.

    Positively worded (odd) items and negatively worded (even) items get different
    colours: high is good for the first, low for the second.

    Parameters
    ----------
    summary : pandas.DataFrame
        Columns ``item`` (``sus1`` .. ``sus10``), ``mean``, optionally ``ci_low``/``ci_high``.
    ax : matplotlib.axes.Axes, optional
    title : str
    items : sequence of 10 str
        Item texts for the labels.

    Returns
    -------
    matplotlib.axes.Axes
    """
    _need(summary, ["item", value], "SUS item summary")
    ax = _axes(ax, (9, 5))
    table = summary.set_index("item")
    for i, col in enumerate(SUS_COLUMNS):
        if col not in table.index:
            continue
        row = table.loc[col]
        positive = i % 2 == 0
        color = "#2b7bba" if positive else "#d9822b"
        ax.barh(i, row[value], color=color, label=("positive wording (high = good)" if i == 0 else
                                                   "negative wording (low = good)" if i == 1 else None))
        if "ci_low" in row and pd.notna(row["ci_low"]):
            ax.errorbar(row[value], i, xerr=[[row[value] - row["ci_low"]], [row["ci_high"] - row[value]]],
                        fmt="none", ecolor="black", capsize=3, lw=1)
    labels = [f"Q{i + 1}  {t if len(t) <= 55 else t[:52] + '...'}" for i, t in enumerate(items)]
    ax.set_yticks(range(10))
    ax.set_yticklabels(labels, fontsize=8)
    ax.invert_yaxis()
    ax.axvline(3, color="0.5", ls="--", lw=1)
    ax.set_xlim(1, 5.2)
    ax.set_xlabel("Mean answer (1 = strongly disagree, 5 = strongly agree)")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(axis="x", alpha=0.3)
    return ax


def _group_x(df: pd.DataFrame, group: str | None):
    """An x column 'Q1' or 'Q1\\nfemale' for question x group bars."""
    if group is None:
        return df.assign(_x=df["question"].astype(str))
    return df.assign(_x=df["question"].astype(str) + "\n" + df[group].astype(str))


def plot_votes(shares: pd.DataFrame, *, group: str | None = None, ax=None,
               title: str = "Votes on the preference questions"):
    """Stacked bars: share of each answer per question (and group) (MagicToon Fig. 14).

    Parameters
    ----------
    shares : pandas.DataFrame
        From :func:`~creator_nb.study.scoring.vote_shares`: ``question``, [group],
        ``answer``, ``share``, ``n``.
    group : str, optional
        The group column (``"gender"``).
    ax : matplotlib.axes.Axes, optional
    title : str

    Returns
    -------
    matplotlib.axes.Axes
    """
    _need(shares, ["question", "answer", "share"] + ([group] if group else []), "vote shares")
    ax = _axes(ax)
    data = _group_x(shares, group)
    xs = list(dict.fromkeys(data["_x"]))
    answers = _order(data["answer"])
    colors = plt.get_cmap("tab10").colors
    bottom = np.zeros(len(xs))
    for j, a in enumerate(answers):
        sub = data[data["answer"] == a].set_index("_x")["share"].reindex(xs).fillna(0).to_numpy() * 100
        bars = ax.bar(range(len(xs)), sub, bottom=bottom, color=colors[j % 10], label=a, edgecolor="white")
        ax.bar_label(bars, labels=[f"{v:.0f}%" if v >= 6 else "" for v in sub], label_type="center",
                     fontsize=8, color="white")
        bottom += sub
    ns = data.drop_duplicates("_x").set_index("_x")["n"].reindex(xs) if "n" in data else None
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels([f"{x}\n(n={int(ns[x])})" if ns is not None else x for x in xs], fontsize=8)
    ax.set_ylim(0, 100)
    ax.set_ylabel("Share of participants (%)")
    ax.set_title(title)
    ax.legend(fontsize=8, bbox_to_anchor=(1.01, 1), loc="upper left")
    return ax


def plot_ranking_scores(summary: pd.DataFrame, *, group: str | None = None, ax=None, option_order=None,
                        title: str = "Mean ranking scores (3 = ranked first)", n_options: int = 3,
                        bounds: pd.DataFrame | None = None):
    """Grouped bars: mean ranking score per option and question (MagicToon Fig. 15).

    Parameters
    ----------
    summary : pandas.DataFrame
        ``question``, [group], ``option``, ``mean`` and optionally ``ci_low``/``ci_high``
        (:func:`~creator_nb.study.stats.describe` of :func:`~creator_nb.study.scoring.ranking_scores`).
        Rows with NaN mean but ``ci_low``/``ci_high`` are drawn as ranges (bounds).
    group : str, optional
    ax : matplotlib.axes.Axes, optional
    option_order : sequence, optional
    title : str
    n_options : int
        Top of the score scale.
    bounds : pandas.DataFrame, optional
        A range each mean must lie in (``question``, [group], ``option``, ``low``, ``high``,
        e.g. implied by printed first-rank shares): drawn as a black bracket on each bar.

    Returns
    -------
    matplotlib.axes.Axes
    """
    _need(summary, ["question", "option", "mean"], "ranking summary")
    ax = _axes(ax)
    data = _group_x(summary, group)
    _grouped_bars(ax, data, "_x", "option", "mean", hue_order=option_order, annotate=True)
    extra = []
    if bounds is not None:
        _need(bounds, ["question", "option", "low", "high"] + ([group] if group else []), "score bounds")
        xs = list(dict.fromkeys(data["_x"]))
        opts = _order(data["option"]) if option_order is None else list(option_order)
        width = 0.8 / len(opts)
        b = _group_x(bounds, group)
        for xv, opt, low, high in zip(b["_x"], b["option"], b["low"], b["high"]):
            if xv in xs and opt in opts:
                x = xs.index(xv) - 0.4 + width * (opts.index(opt) + 0.5)
                ax.plot([x, x], [low, high], "-", color="black", lw=1.2, marker="_", ms=8, zorder=5)
        extra = [Line2D([], [], color="black", marker="_", ms=8, lw=1.2,
                        label="range the printed first ranks allow")]
    ax.set_ylim(0, n_options + 0.3)
    ax.set_ylabel(f"Mean score (1-{n_options})")
    ax.set_title(title)
    _legend(ax, extra, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return ax


def plot_first_rank_shares(shares: pd.DataFrame, *, group: str | None = None, ax=None, option_order=None,
                           title: str = "Share ranking each system first", printed: pd.DataFrame | None = None):
    """Grouped bars: percentage of participants ranking each option first (MagicToon Fig. 16).

    Parameters
    ----------
    shares : pandas.DataFrame
        From :func:`~creator_nb.study.scoring.first_rank_shares`: ``question``, [group],
        ``answer``, ``share`` (0-1).
    group : str, optional
    ax : matplotlib.axes.Axes, optional
    option_order : sequence, optional
    title : str
    printed : pandas.DataFrame, optional
        The paper's shares (``question``, [group], ``answer``, ``share`` 0-1; NaN = not
        printed): black diamonds, the bars without one hatched.

    Returns
    -------
    matplotlib.axes.Axes
    """
    _need(shares, ["question", "answer", "share"] + ([group] if group else []), "first-rank shares")
    ax = _axes(ax)
    lookup = None if printed is None else _printed_lookup(_group_x(printed, group), "_x", "answer", "share")
    _grouped_bars(ax, _group_x(shares, group), "_x", "answer", "share", hue_order=option_order,
                  percent=True, annotate=True, lo="_none", hi="_none", printed=lookup)
    extra = _printed_legend(lookup)
    ax.set_ylim(0, 100)
    ax.set_ylabel("Ranked first (%)")
    ax.set_title(title)
    _legend(ax, extra, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return ax
