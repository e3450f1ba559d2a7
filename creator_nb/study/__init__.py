"""Usability-study toolkit: questionnaires in Jupyter, scoring, statistics, figures.

Run a study (CREATOR: NASA-TLX after T1-T3, SUS at the end; MagicToon: TLX per
task plus preference and ranking questions) with the forms of
:mod:`creator_nb.study.widgets`, which write to a crash-safe
:class:`ResponseStore`; or read an export with :func:`read_csv`; then score,
test and plot.

Modules
-------
instruments  item texts, scales, the MagicToon questions
io           read_csv / from_frame: any export -> the canonical table
store        ResponseStore (SQLite, atomic, deduplicated by response id)
scoring      SUS, raw/weighted TLX, SUS grades, ranking scores, vote shares, alpha
stats        descriptives, Friedman/Wilcoxon/paired t, between-group tests
plots        the papers' study figures
widgets      TLXForm, TLXPairsForm, SUSForm, PreferenceForm
simulate     seeded SIMULATED datasets that reproduce what the papers print
paper_data   the numbers and statements the papers print, with their sources
"""
from __future__ import annotations

from creator_nb.study.instruments import (
    MAGICTOON_QUESTIONS,
    SUS_ITEMS,
    TLX_DIMENSIONS,
    ChoiceQuestion,
    RankingQuestion,
)
from creator_nb.study.io import from_frame, read_csv
from creator_nb.study.scoring import (
    cronbach_alpha,
    first_rank_shares,
    ranking_score_bounds,
    ranking_scores,
    sus_acceptability,
    sus_adjective,
    sus_contributions,
    sus_grade,
    sus_scores,
    tlx_scores,
    tlx_weights,
    vote_shares,
)
from creator_nb.study.stats import (
    between_groups,
    compare_shares,
    describe,
    describe_items,
    holm,
    within_subjects,
)
from creator_nb.study.store import Response, ResponseStore, pseudonymize

__all__ = [
    "read_csv", "from_frame",
    "sus_scores", "sus_contributions", "sus_grade", "sus_adjective", "sus_acceptability",
    "tlx_scores", "tlx_weights", "ranking_scores", "ranking_score_bounds", "vote_shares",
    "first_rank_shares", "cronbach_alpha",
    "describe", "describe_items", "within_subjects", "between_groups", "compare_shares", "holm",
    "Response", "ResponseStore", "pseudonymize",
    "TLX_DIMENSIONS", "SUS_ITEMS", "MAGICTOON_QUESTIONS", "ChoiceQuestion", "RankingQuestion",
]


def __getattr__(name):  # widgets and plots import ipywidgets / matplotlib: load them on demand
    lazy = {"TLXForm", "TLXPairsForm", "SUSForm", "PreferenceForm"}
    if name in lazy:
        from creator_nb.study import widgets
        return getattr(widgets, name)
    raise AttributeError(f"module 'creator_nb.study' has no attribute {name!r}")
