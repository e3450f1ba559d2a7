"""Scoring: raw and weighted NASA-TLX, SUS, SUS grades, rankings, votes, Cronbach's alpha.

Pure functions, pandas in and pandas out; inputs are never modified.  Answer
tables are validated with :func:`creator_nb.study.io.from_frame`, so a raw
export table works as well as the canonical one.

References
----------
- Hart & Staveland (1988): raw TLX is the mean of the six ratings; the weighted
  TLX weights each rating by how often its dimension was chosen in the 15
  pairwise comparisons and divides by 15.
- Brooke (1996): SUS = 2.5 x sum of item contributions (odd items x-1, even 5-x).
- Sauro, J. & Lewis, J. R. (2016). *Quantifying the User Experience*, 2nd ed.,
  Table 8.5: the curved grading scale (A+ .. F) for SUS.
- Bangor, Kortum & Miller (2008), *IJHCI* 24(6): acceptability ranges; and
  (2009), *J. Usability Studies* 4(3), Table 3: mean SUS of each adjective.
- MagicToon section 6.4: ranking scores 3/2/1 and first-rank percentages.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from creator_nb.errors import StudyDataError
from creator_nb.study.instruments import SUS_COLUMNS, TLX_DIMENSIONS, TLX_PAIRS, TLX_SCALES, pair_column
from creator_nb.study.io import from_frame

__all__ = [
    "sus_contributions",
    "sus_scores",
    "sus_grade",
    "sus_adjective",
    "sus_acceptability",
    "SAURO_LEWIS_GRADES",
    "BANGOR_ADJECTIVES",
    "tlx_weights",
    "tlx_scores",
    "ranking_scores",
    "vote_shares",
    "first_rank_shares",
    "cronbach_alpha",
    "ranking_score_bounds",
]

#: Sauro & Lewis (2016) Table 8.5: (grade, lowest SUS score of the grade, percentile range).
SAURO_LEWIS_GRADES: tuple[tuple[str, float, str], ...] = (
    ("F", 0.0, "0-14"), ("D", 51.7, "15-34"), ("C-", 62.7, "35-40"), ("C", 65.0, "41-59"),
    ("C+", 71.1, "60-64"), ("B-", 72.6, "65-69"), ("B", 74.1, "70-79"), ("B+", 77.2, "80-84"),
    ("A-", 78.9, "85-89"), ("A", 80.8, "90-95"), ("A+", 84.1, "96-100"),
)

#: Bangor, Kortum & Miller (2009) Table 3: adjective and the mean SUS score of the
#: studies' participants who chose it.
BANGOR_ADJECTIVES: tuple[tuple[str, float], ...] = (
    ("Worst imaginable", 12.5), ("Awful", 20.3), ("Poor", 35.7), ("OK", 50.9),
    ("Good", 71.4), ("Excellent", 85.5), ("Best imaginable", 90.9),
)


def _keys(df: pd.DataFrame) -> list[str]:
    return ["participant"] + (["task"] if "task" in df.columns else [])


def _carried(tidy: pd.DataFrame) -> list[str]:
    """Key columns plus the extra columns (gender, ...) a score table carries along."""
    items = set(SUS_COLUMNS) | set(TLX_DIMENSIONS) | {pair_column(a, b) for a, b in TLX_PAIRS}
    return [c for c in tidy.columns if c not in items and c not in ("response_id", "submitted_at", "scale")]


def _check_scores(score):
    arr = np.asarray(score, dtype=float)
    bad = ~np.isfinite(arr) | (arr < 0) | (arr > 100)
    if bad.any():
        raise StudyDataError(f"SUS scores must be numbers in 0-100; got {arr[bad][:5].tolist()}.")
    return arr


def _lookup(score, bounds, labels):
    arr = _check_scores(score)
    out = np.asarray(labels, dtype=object)[np.searchsorted(bounds, np.atleast_1d(arr), side="right")]
    return _shaped(out, arr, score)


def _shaped(out, arr, score):
    if isinstance(score, pd.Series):
        return pd.Series(out, index=score.index, name=score.name)
    return out[0] if arr.ndim == 0 else out


def sus_contributions(df: pd.DataFrame) -> pd.DataFrame:
    """Each SUS item's contribution, 0 (worst) to 4 (best).

    Parameters
    ----------
    df : pandas.DataFrame
        SUS answers (canonical or any layout :func:`~creator_nb.study.io.from_frame` reads).

    Returns
    -------
    pandas.DataFrame
        Key columns and ``sus1`` .. ``sus10`` as contributions: odd items ``x - 1``,
        even items ``5 - x``.
    """
    tidy = from_frame(df, "sus")
    out = tidy[_carried(tidy)].copy()
    for i, col in enumerate(SUS_COLUMNS, start=1):
        out[col] = tidy[col] - 1 if i % 2 else 5 - tidy[col]
    return out


def sus_scores(df: pd.DataFrame) -> pd.DataFrame:
    """SUS score 0-100 of each participant (per task where there are tasks).

    Parameters
    ----------
    df : pandas.DataFrame
        SUS answers 1-5 (canonical, or any export :func:`~creator_nb.study.io.from_frame` reads).

    Returns
    -------
    pandas.DataFrame
        Columns ``participant``, [``task``], any extra columns of the input
        (``gender`` ...), ``sus`` (float, 0-100).
    """
    contrib = sus_contributions(df)
    out = contrib[_carried(contrib)].copy()
    out["sus"] = contrib[list(SUS_COLUMNS)].sum(axis=1).astype(float) * 2.5
    return out


def sus_grade(score):
    """Letter grade of a SUS score on the Sauro-Lewis curved grading scale.

    Parameters
    ----------
    score : float, array-like or pandas.Series
        SUS scores, 0-100.

    Returns
    -------
    str, numpy.ndarray of str or pandas.Series
        ``"A+"`` (84.1-100) .. ``"F"`` (0-51.6), see :data:`SAURO_LEWIS_GRADES`.
    """
    return _lookup(score, [g[1] for g in SAURO_LEWIS_GRADES[1:]], [g[0] for g in SAURO_LEWIS_GRADES])


def sus_adjective(score):
    """Bangor's adjective for a SUS score.

    Each score gets the adjective whose mean SUS (Bangor et al. 2009, Table 3) is
    nearest, i.e. the cut points are the midpoints between adjacent means.

    Parameters
    ----------
    score : float, array-like or pandas.Series
        SUS scores, 0-100.

    Returns
    -------
    str, numpy.ndarray of str or pandas.Series
        ``"Worst imaginable"``, ``"Awful"``, ``"Poor"``, ``"OK"``, ``"Good"``,
        ``"Excellent"`` or ``"Best imaginable"``.
    """
    means = np.array([m for _, m in BANGOR_ADJECTIVES])
    return _lookup(score, (means[:-1] + means[1:]) / 2, [a for a, _ in BANGOR_ADJECTIVES])


def sus_acceptability(score):
    """Bangor et al. (2008) acceptability range of a SUS score.

    Parameters
    ----------
    score : float, array-like or pandas.Series
        SUS scores, 0-100.

    Returns
    -------
    str, numpy.ndarray of str or pandas.Series
        ``"not acceptable"`` below 50, ``"marginal"`` from 50 to 70, ``"acceptable"`` above 70.
    """
    arr = _check_scores(score)
    a1 = np.atleast_1d(arr)
    labels = np.where(a1 > 70, "acceptable", np.where(a1 >= 50, "marginal", "not acceptable")).astype(object)
    return _shaped(labels, arr, score)


def tlx_weights(df: pd.DataFrame) -> pd.DataFrame:
    """Weights of the six TLX dimensions from the 15 pairwise comparisons.

    Parameters
    ----------
    df : pandas.DataFrame
        Columns ``participant``, [``task``] and the 15 ``a_vs_b`` columns
        (:func:`~creator_nb.study.instruments.pair_column`) holding the chosen dimension.

    Returns
    -------
    pandas.DataFrame
        Key columns and one column per dimension: how often it was chosen (0-5);
        each row sums to 15.
    """
    pairs = [pair_column(a, b) for a, b in TLX_PAIRS]
    missing = [p for p in pairs if p not in df.columns]
    if missing:
        raise StudyDataError(f"Missing pairwise comparison column(s): {', '.join(missing)}.",
                             hint="The weighted TLX needs all 15 comparisons (TLXPairsForm collects them).")
    if "participant" not in df.columns:
        raise StudyDataError("No 'participant' column in the pairwise comparisons.")
    problems = []
    out = df[_keys(df)].copy().reset_index(drop=True)
    counts = {d: np.zeros(len(df), dtype=np.int64) for d in TLX_DIMENSIONS}
    for p, (a, b) in zip(pairs, TLX_PAIRS):
        for row, value in enumerate(df[p].to_numpy()):
            if value not in (a, b):
                problems.append(f"row {df.index[row]}, column {p!r}: {value!r}")
            else:
                counts[value][row] += 1
    if problems:
        raise StudyDataError(f"Invalid pairwise choices: {'; '.join(problems[:12])}.",
                             hint="Each a_vs_b cell must name a or b.")
    for d in TLX_DIMENSIONS:
        out[d] = counts[d]
    return out


def tlx_scores(df: pd.DataFrame, weighted: bool = False, *, weights: pd.DataFrame | None = None,
               reverse_performance: bool = False, scale: str | None = None) -> pd.DataFrame:
    """NASA-TLX workload of each participant (per task where there are tasks).

    Parameters
    ----------
    df : pandas.DataFrame
        TLX ratings (canonical or any export :func:`~creator_nb.study.io.from_frame` reads).
    weighted : bool
        False: raw TLX, the mean of the six ratings. True: weighted TLX,
        ``sum(weight_d * rating_d) / 15``.
    weights : pandas.DataFrame, optional
        Output of :func:`tlx_weights` (per participant, or per participant and
        task). Without it the 15 pairwise columns of ``df`` are used.
    reverse_performance : bool
        The standard TLX performance scale runs from "perfect" (low) to "failure"
        (high). Forms that ask "how well did you do" (high = good, as CREATOR's and
        MagicToon's discussions read it) need ``True`` so high still means workload.
    scale : {"0-100", "1-5"}, optional
        The ratings' scale, for reversing performance; default ``df.attrs["scale"]`` or inferred.

    Returns
    -------
    pandas.DataFrame
        Columns ``participant``, [``task``], extra input columns, ``raw_tlx`` or
        ``weighted_tlx``, on the ratings' scale.
    """
    tidy = from_frame(df, "tlx", scale=scale or df.attrs.get("scale"))
    ratings = tidy[list(TLX_DIMENSIONS)].astype(float)
    if reverse_performance:
        lo, hi, _ = TLX_SCALES[tidy.attrs["scale"]]
        ratings["performance"] = lo + hi - ratings["performance"]
    keys = _keys(tidy)
    out = tidy[_carried(tidy)].copy()
    if not weighted:
        if weights is not None:
            raise StudyDataError("weights= was given but weighted=False.", hint="Pass weighted=True.")
        out["raw_tlx"] = ratings.mean(axis=1)
        return out
    w = tlx_weights(tidy) if weights is None else weights
    on = [k for k in keys if k in w.columns]
    if "participant" not in on:
        raise StudyDataError("The weights table has no 'participant' column.")
    merged = tidy[keys].merge(w[on + list(TLX_DIMENSIONS)], on=on, how="left", validate="many_to_one")
    lacking = merged[list(TLX_DIMENSIONS)].isna().any(axis=1)
    if lacking.any():
        who = merged.loc[lacking, keys].astype(str).agg("/".join, axis=1).tolist()
        raise StudyDataError(f"No pairwise weights for: {', '.join(who[:12])}.",
                             hint="Every rated participant (and task) needs the 15 comparisons.")
    wv = merged[list(TLX_DIMENSIONS)].to_numpy(dtype=float)
    if not np.allclose(wv.sum(axis=1), 15):
        raise StudyDataError("Each participant's TLX weights must sum to 15 (one per comparison).")
    out["weighted_tlx"] = (wv * ratings.to_numpy()).sum(axis=1) / 15.0
    return out


def _require(df: pd.DataFrame, cols, what: str):
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise StudyDataError(f"The {what} table lacks column(s) {', '.join(map(repr, missing))}.",
                             hint=f"Columns are: {', '.join(map(str, df.columns))}.")


def ranking_scores(df: pd.DataFrame) -> pd.DataFrame:
    """Points of each ranked option: rank 1 of n earns n, rank n earns 1 (3/2/1 for three).

    Parameters
    ----------
    df : pandas.DataFrame
        Long rankings: ``participant``, ``question``, ``option``, ``rank`` (1 = best)
        and any grouping columns.

    Returns
    -------
    pandas.DataFrame
        A copy with a ``score`` column added.

    Raises
    ------
    StudyDataError
        A participant's ranks for a question are not a permutation of 1..n.
    """
    _require(df, ["participant", "question", "option", "rank"], "rankings")
    out = df.copy()
    ranks = pd.to_numeric(out["rank"], errors="coerce")
    n = out.groupby("question")["option"].transform("nunique")
    bad = []
    for (pid, q), grp in out.assign(_r=ranks).groupby(["participant", "question"], sort=False):
        if sorted(grp["_r"].tolist()) != list(range(1, grp["option"].nunique() + 1)) or \
                len(grp) != n.loc[grp.index[0]]:
            bad.append(f"participant {pid}, {q} (rows {', '.join(map(str, grp.index))})")
    if bad:
        raise StudyDataError(f"Ranks are not 1..n once each for: {'; '.join(bad[:12])}.",
                             hint="Every participant ranks every option exactly once.")
    out["score"] = (n - ranks + 1).astype(int)
    return out


def vote_shares(df: pd.DataFrame, by: str | list[str] | None = None, *, answer: str = "choice") -> pd.DataFrame:
    """How many participants chose each answer of each question, and what share.

    Parameters
    ----------
    df : pandas.DataFrame
        Long votes: ``participant``, ``question``, ``choice`` (or ``answer=``) and grouping columns.
    by : str or list of str, optional
        Grouping columns (``"gender"``); shares are within each group.
    answer : str
        The column holding the answer.

    Returns
    -------
    pandas.DataFrame
        Columns ``question``, [by ...], ``answer``, ``count``, ``n``, ``share`` (0-1).
        Answers nobody in a group chose appear with count 0.
    """
    by = [] if by is None else ([by] if isinstance(by, str) else list(by))
    _require(df, ["participant", "question", answer] + by, "votes")
    if df[["participant", "question"]].duplicated().any():
        dup = df.index[df[["participant", "question"]].duplicated(keep=False)]
        raise StudyDataError(f"A participant answers a question twice (rows {', '.join(map(str, dup[:12]))}).")
    rows = []
    for q, qdf in df.groupby("question", sort=False):
        options = list(dict.fromkeys(qdf[answer]))
        groups = qdf.groupby(by, sort=True) if by else [((), qdf)]
        for g, gdf in groups:
            g = g if isinstance(g, tuple) else (g,)
            counts = gdf[answer].value_counts()
            for opt in options:
                rows.append({"question": q, **dict(zip(by, g)), "answer": opt,
                             "count": int(counts.get(opt, 0)), "n": len(gdf)})
    out = pd.DataFrame(rows)
    out["share"] = out["count"] / out["n"]
    return out


def first_rank_shares(df: pd.DataFrame, by: str | list[str] | None = None) -> pd.DataFrame:
    """Share of participants who ranked each option first (MagicToon Fig. 16).

    Parameters
    ----------
    df : pandas.DataFrame
        Long rankings as in :func:`ranking_scores`.
    by : str or list of str, optional
        Grouping columns.

    Returns
    -------
    pandas.DataFrame
        As :func:`vote_shares`, ``answer`` being the option; every option appears.
    """
    by = [] if by is None else ([by] if isinstance(by, str) else list(by))
    scored = ranking_scores(df)
    scored["_first"] = scored["rank"].astype(int) == 1
    out = (scored.groupby(["question"] + by + ["option"], sort=False)["_first"]
           .agg(count="sum", n="size").reset_index().rename(columns={"option": "answer"}))
    out["count"] = out["count"].astype(int)
    out["share"] = out["count"] / out["n"]
    return out


def cronbach_alpha(items: pd.DataFrame) -> float:
    """Cronbach's alpha of a set of items (internal consistency).

    ``alpha = k / (k - 1) * (1 - sum(item variances) / variance(total))``.
    For SUS pass :func:`sus_contributions` (recoded items), not the raw answers,
    or the negatively worded items cancel the positive ones.

    Parameters
    ----------
    items : pandas.DataFrame
        One row per respondent, one numeric column per item (``k >= 2``); key
        columns ``participant`` and ``task`` are ignored.

    Returns
    -------
    float
        Alpha (at most 1; may be negative).
    """
    block = items.drop(columns=[c for c in ("participant", "task") if c in items.columns])
    try:
        block = block.apply(pd.to_numeric, errors="raise").astype(float)
    except (ValueError, TypeError) as exc:
        raise StudyDataError(f"Cronbach's alpha needs numeric items: {exc}.") from None
    if block.shape[1] < 2 or block.shape[0] < 2:
        raise StudyDataError(f"Cronbach's alpha needs >= 2 items and >= 2 respondents, got {block.shape}.")
    if block.isna().any().any():
        where = [f"{c}" for c in block.columns[block.isna().any()]]
        raise StudyDataError(f"Missing answers in column(s) {', '.join(where)}.")
    total_var = block.sum(axis=1).var(ddof=1)
    if total_var == 0:
        raise StudyDataError("Cronbach's alpha is undefined: every respondent has the same total.")
    k = block.shape[1]
    return float(k / (k - 1) * (1 - block.var(ddof=1).sum() / total_var))


def ranking_score_bounds(first_share, n_options: int = 3) -> tuple:
    """Range of an option's mean ranking score when only its first-rank share is known.

    With ``n`` options the score is ``n`` for rank 1 .. 1 for rank ``n``. If a share
    ``f`` ranked the option first, the mean is lowest when everyone else ranked it
    last and highest when everyone else ranked it second:
    ``[n f + (1 - f), n f + (n - 1)(1 - f)]``.

    Parameters
    ----------
    first_share : float or array-like
        Share (0-1) of participants who ranked the option first.
    n_options : int
        Number of ranked options (>= 2).

    Returns
    -------
    (low, high) : tuple of float or numpy.ndarray
    """
    f = np.asarray(first_share, dtype=float)
    if n_options < 2 or np.any((f < 0) | (f > 1)) or not np.all(np.isfinite(f)):
        raise StudyDataError("ranking_score_bounds needs shares in 0-1 and n_options >= 2.")
    low = n_options * f + (1 - f)
    high = n_options * f + (n_options - 1) * (1 - f)
    return (low.item(), high.item()) if f.ndim == 0 else (low, high)
