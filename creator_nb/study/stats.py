"""Statistics for study scores: descriptives, within-subject and between-group tests.

Thin, validated wrappers over :mod:`scipy.stats`, pandas in and out, each test
with an effect size:

- :func:`describe`: n, mean, SD, SEM and a t confidence interval.
- :func:`within_subjects`: Friedman (Kendall's W) over all conditions; for every
  pair, Wilcoxon signed-rank (matched-pairs rank-biserial r) and paired t
  (Cohen's d_z), both with Holm-corrected p values.
- :func:`between_groups`: Mann-Whitney U (rank-biserial r) and Welch's t
  (Cohen's d) for two groups, Kruskal-Wallis (epsilon squared) for more.
- :func:`compare_shares`: chi-square test of independence of answers and group
  (Cramer's V; Fisher's exact p for 2x2 tables).
"""
from __future__ import annotations

from itertools import combinations

import numpy as np
import pandas as pd
from scipy import stats

from creator_nb.errors import StudyDataError

__all__ = ["describe", "describe_items", "holm", "within_subjects", "between_groups", "compare_shares"]


def _as_list(x) -> list:
    return [] if x is None else ([x] if isinstance(x, str) else list(x))


def _numeric(df: pd.DataFrame, value: str, needed) -> pd.DataFrame:
    missing = [c for c in [value, *needed] if c not in df.columns]
    if missing:
        raise StudyDataError(f"Missing column(s) {', '.join(map(repr, missing))}.",
                             hint=f"Columns are: {', '.join(map(str, df.columns))}.")
    out = df.copy()
    num = pd.to_numeric(out[value], errors="coerce")
    bad = num.isna() & out[value].notna()
    if bad.any():
        raise StudyDataError(f"Non-numeric values in column {value!r} at rows "
                             f"{', '.join(map(str, out.index[bad][:12]))}.")
    out[value] = num.astype(float)
    return out


def describe(df: pd.DataFrame, value: str, by=None, confidence: float = 0.95) -> pd.DataFrame:
    """Mean, standard deviation and confidence interval of a score, per group.

    Parameters
    ----------
    df : pandas.DataFrame
        Scores, one row per observation.
    value : str
        The score column.
    by : str or list of str, optional
        Group columns (``"task"``, ``["task", "dimension"]``).
    confidence : float
        Level of the two-sided t interval ``mean +- t * SD / sqrt(n)``.

    Returns
    -------
    pandas.DataFrame
        Columns by..., ``n``, ``mean``, ``sd`` (ddof=1), ``sem``, ``ci_low``,
        ``ci_high`` (NaN where n < 2).
    """
    by = _as_list(by)
    data = _numeric(df, value, by).dropna(subset=[value])
    groups = data.groupby(by, sort=False)[value] if by else [((), data[value])]
    rows = []
    for key, s in groups:
        key = key if isinstance(key, tuple) else (key,)
        n, mean = len(s), s.mean()
        sd = s.std(ddof=1) if n > 1 else np.nan
        sem = sd / np.sqrt(n) if n > 1 else np.nan
        half = stats.t.ppf(0.5 + confidence / 2, n - 1) * sem if n > 1 else np.nan
        rows.append({**dict(zip(by, key)), "n": n, "mean": mean, "sd": sd, "sem": sem,
                     "ci_low": mean - half, "ci_high": mean + half})
    return pd.DataFrame(rows)


def holm(p) -> np.ndarray:
    """Holm-Bonferroni adjusted p values.

    Parameters
    ----------
    p : array-like of float, shape (m,)

    Returns
    -------
    numpy.ndarray, shape (m,)
        ``p_(i) * (m - i + 1)`` in ascending order of p, made monotone and capped at 1.
    """
    p = np.asarray(p, dtype=float)
    m = p.size
    order = np.argsort(p)
    adj = np.minimum(np.maximum.accumulate((m - np.arange(m)) * p[order]), 1.0)
    out = np.empty(m)
    out[order] = adj
    return out


def _wilcoxon(d: np.ndarray):
    nz = d[d != 0]
    if nz.size == 0:
        return 0.0, 1.0, 0.0
    res = stats.wilcoxon(nz)
    ranks = stats.rankdata(np.abs(nz))
    r = (ranks[nz > 0].sum() - ranks[nz < 0].sum()) / ranks.sum()
    return float(res.statistic), float(res.pvalue), float(r)


def within_subjects(df: pd.DataFrame, value: str, condition: str = "task",
                    subject: str = "participant") -> dict[str, pd.DataFrame]:
    """Compare conditions measured on the same participants.

    Parameters
    ----------
    df : pandas.DataFrame
        Long scores: one row per subject and condition.
    value, condition, subject : str
        Column names.

    Returns
    -------
    dict
        ``"friedman"``: one row (``k``, ``n``, ``chi2``, ``p``, ``kendall_w``), NaN
        when there are fewer than three conditions; ``"pairwise"``: one row per pair
        ``a``, ``b``, ``n``, ``mean_diff`` (a - b), ``wilcoxon_w``, ``wilcoxon_p``,
        ``wilcoxon_p_holm``, ``rank_biserial``, ``t``, ``t_p``, ``t_p_holm``, ``cohen_dz``.
        Only subjects with every condition are used; ``n`` says how many.
    """
    data = _numeric(df, value, [condition, subject])
    if data.duplicated([subject, condition]).any():
        dup = data.index[data.duplicated([subject, condition], keep=False)]
        raise StudyDataError(f"A subject has several rows for one condition (rows {', '.join(map(str, dup[:12]))}).",
                             hint="Aggregate first (one score per subject and condition).")
    wide = data.pivot(index=subject, columns=condition, values=value).dropna()
    conds = [c for c in dict.fromkeys(data[condition]) if c in wide.columns]
    k, n = len(conds), len(wide)
    if k < 2 or n < 2:
        raise StudyDataError(f"Need >= 2 conditions and >= 2 complete subjects, got {k} and {n}.")
    if k >= 3:
        chi2, p = stats.friedmanchisquare(*(wide[c].to_numpy() for c in conds))
        fried = {"k": k, "n": n, "chi2": float(chi2), "p": float(p), "kendall_w": float(chi2 / (n * (k - 1)))}
    else:
        fried = {"k": k, "n": n, "chi2": np.nan, "p": np.nan, "kendall_w": np.nan}
    rows = []
    for a, b in combinations(conds, 2):
        d = (wide[a] - wide[b]).to_numpy()
        wstat, wp, r = _wilcoxon(d)
        sd = d.std(ddof=1)
        if sd > 0:
            t, tp = stats.ttest_rel(wide[a], wide[b])
        else:
            t, tp = (np.nan, np.nan) if d.mean() != 0 else (0.0, 1.0)
        rows.append({"a": a, "b": b, "n": n, "mean_diff": float(d.mean()), "wilcoxon_w": wstat,
                     "wilcoxon_p": wp, "rank_biserial": r, "t": float(t), "t_p": float(tp),
                     "cohen_dz": float(d.mean() / sd) if sd > 0 else np.nan})
    pair = pd.DataFrame(rows)
    pair.insert(pair.columns.get_loc("wilcoxon_p") + 1, "wilcoxon_p_holm", holm(pair["wilcoxon_p"]))
    tp = pair["t_p"].to_numpy()
    adj = np.full(tp.shape, np.nan)
    ok = ~np.isnan(tp)
    adj[ok] = holm(tp[ok])
    pair.insert(pair.columns.get_loc("t_p") + 1, "t_p_holm", adj)
    return {"friedman": pd.DataFrame([fried]), "pairwise": pair}


def between_groups(df: pd.DataFrame, value: str, group: str, by=None) -> pd.DataFrame:
    """Compare independent groups (MagicToon: female vs male), optionally per task.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per observation.
    value, group : str
        Score and group columns.
    by : str or list of str, optional
        Run the comparison separately within each value of these columns.

    Returns
    -------
    pandas.DataFrame
        One row per ``by`` cell. Two groups: ``groups``, ``n``, ``mean_a``,
        ``mean_b``, ``u``, ``u_p``, ``rank_biserial`` (positive: group a higher),
        ``t``, ``t_p`` (Welch), ``cohen_d`` (pooled SD). More groups: ``h``,
        ``h_p`` (Kruskal-Wallis), ``epsilon_sq``.
    """
    by = _as_list(by)
    data = _numeric(df, value, [group, *by]).dropna(subset=[value, group])
    cells = data.groupby(by, sort=False) if by else [((), data)]
    rows = []
    for key, cell in cells:
        key = key if isinstance(key, tuple) else (key,)
        names = sorted(cell[group].unique(), key=str)
        samples = [cell.loc[cell[group] == g, value].to_numpy() for g in names]
        row = {**dict(zip(by, key)), "groups": " vs ".join(map(str, names)),
               "n": " / ".join(str(len(s)) for s in samples)}
        if len(names) < 2 or min(len(s) for s in samples) < 2:
            raise StudyDataError(f"Need >= 2 groups with >= 2 observations each in {row}.")
        if len(names) == 2:
            x, y = samples
            u, up = stats.mannwhitneyu(x, y, alternative="two-sided")
            t, tp = stats.ttest_ind(x, y, equal_var=False)
            pooled = np.sqrt(((len(x) - 1) * x.var(ddof=1) + (len(y) - 1) * y.var(ddof=1)) / (len(x) + len(y) - 2))
            row.update({"mean_a": x.mean(), "mean_b": y.mean(), "u": float(u), "u_p": float(up),
                        "rank_biserial": float(2 * u / (len(x) * len(y)) - 1), "t": float(t), "t_p": float(tp),
                        "cohen_d": float((x.mean() - y.mean()) / pooled) if pooled > 0 else np.nan})
        else:
            h, hp = stats.kruskal(*samples)
            N = sum(len(s) for s in samples)
            row.update({"h": float(h), "h_p": float(hp), "epsilon_sq": float(h / (N - 1))})
        rows.append(row)
    return pd.DataFrame(rows)


def compare_shares(df: pd.DataFrame, group: str, answer: str = "choice", question: str = "question") -> pd.DataFrame:
    """Do groups answer differently? Chi-square test per question.

    Parameters
    ----------
    df : pandas.DataFrame
        Long answers: one row per participant and question.
    group, answer, question : str
        Column names.

    Returns
    -------
    pandas.DataFrame
        One row per question: ``question``, ``n``, ``chi2``, ``dof``, ``p``,
        ``cramers_v``, ``fisher_p`` (2x2 tables only, else NaN). With small counts
        (expected < 5) prefer the Fisher p where given.
    """
    missing = [c for c in (group, answer, question) if c not in df.columns]
    if missing:
        raise StudyDataError(f"Missing column(s) {', '.join(map(repr, missing))}.")
    rows = []
    for q, sub in df.groupby(question, sort=False):
        table = pd.crosstab(sub[group], sub[answer])
        if table.shape[0] < 2 or table.shape[1] < 2:
            rows.append({"question": q, "n": int(table.to_numpy().sum()), "chi2": np.nan, "dof": 0,
                         "p": np.nan, "cramers_v": np.nan, "fisher_p": np.nan})
            continue
        res = stats.chi2_contingency(table.to_numpy(), correction=False)
        fisher = stats.fisher_exact(table.to_numpy())[1] if table.shape == (2, 2) else np.nan
        rows.append({"question": q, "n": int(table.to_numpy().sum()), "chi2": float(res.statistic),
                     "dof": int(res.dof), "p": float(res.pvalue),
                     "cramers_v": float(stats.contingency.association(table.to_numpy(), method="cramer")),
                     "fisher_p": float(fisher)})
    return pd.DataFrame(rows)


def describe_items(df: pd.DataFrame, items, by=None, confidence: float = 0.95,
                   name: str = "item") -> pd.DataFrame:
    """:func:`describe` for several item columns at once (TLX dimensions, SUS items).

    Parameters
    ----------
    df : pandas.DataFrame
        Wide answers, one column per item.
    items : sequence of str
        The item columns.
    by : str or list of str, optional
        Group columns (``"task"``).
    confidence : float
    name : str
        Name of the column that holds the item (``"dimension"`` for TLX).

    Returns
    -------
    pandas.DataFrame
        Columns by..., ``name``, ``n``, ``mean``, ``sd``, ``sem``, ``ci_low``, ``ci_high``.
    """
    by = _as_list(by)
    missing = [c for c in [*items, *by] if c not in df.columns]
    if missing:
        raise StudyDataError(f"Missing column(s) {', '.join(map(repr, missing))}.")
    long = df.melt(id_vars=by, value_vars=list(items), var_name=name, value_name="_value")
    return describe(long, "_value", by=by + [name], confidence=confidence)
