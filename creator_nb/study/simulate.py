"""Simulated study data that reproduce what the papers print (fixed seed).

The individual answers are invented (SIMULATED); their summaries are not free:

- every number a paper prints is reproduced exactly: MagicToon's 12 printed TLX means
  (Fig. 13, to the printed two decimals) and every first-rank count of Fig. 16, for
  every seed (:data:`creator_nb.study.paper_data.MAGICTOON_TLX_PRINTED`,
  :func:`~creator_nb.study.paper_data.magictoon_first_rank_counts`);
- every statement without a number holds (:data:`~creator_nb.study.paper_data.MAGICTOON_CLAIMS`,
  :data:`~creator_nb.study.paper_data.CREATOR_CLAIMS`): the values the papers do not print
  (:data:`CREATOR_TLX_INVENTED`, :data:`CREATOR_SUS_INVENTED`, :data:`MAGICTOON_TLX_INVENTED`)
  are chosen to satisfy them, and the parts drawn at random (second and third ranks,
  votes) are drawn again until they do. A claim the paper's own numbers contradict
  (``consistent=False``) is not enforced: the numbers win.

Means are hit exactly by :func:`exact_mean_ratings`: answers are drawn around the
target (with a per-participant tendency) and then moved one step at a time, within
the scale, until their sum is the target's. Every table has ``attrs["simulated"] = True``
and participant ids ``SIM-..``.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from creator_nb.errors import StudyDataError
from creator_nb.study import paper_data
from creator_nb.study.instruments import (
    CREATOR_TASKS,
    MAGICTOON_QUESTIONS,
    MAGICTOON_SYSTEMS,
    MAGICTOON_TASKS,
    SUS_COLUMNS,
    TLX_DIMENSIONS,
    ChoiceQuestion,
)

__all__ = [
    "SIMULATED_LABEL",
    "CREATOR_TLX_INVENTED",
    "CREATOR_SUS_INVENTED",
    "MAGICTOON_TLX_INVENTED",
    "exact_mean_ratings",
    "simulate_creator",
    "simulate_magictoon",
    "summarize_creator",
    "summarize_magictoon",
    "check_claims",
]

#: Put this in every title of a plot of simulated data.
SIMULATED_LABEL = "SIMULATED DATA"

#: CREATOR Fig. 12 means on the 1-5 form, NOT printed by the report: chosen (as k/8, eight
#: participants) to satisfy :data:`~creator_nb.study.paper_data.CREATOR_CLAIMS`. Order: TLX_DIMENSIONS
#: (mental, physical, temporal, performance (high = good), effort, frustration).
CREATOR_TLX_INVENTED = {
    "T1": (2.25, 1.625, 1.75, 4.125, 2.375, 1.5),
    "T2": (2.375, 1.5, 1.625, 4.0, 2.5, 1.625),
    "T3": (3.25, 2.625, 1.875, 3.625, 3.25, 1.875),
}
#: CREATOR Fig. 13 item means (1-5), NOT printed: Q2, Q3, Q8, Q9, Q10 favourable, Q1, Q4, Q5 weak,
#: which gives a SUS score of 57.8 ("OK", grade D, "marginal": not "acceptable").
CREATOR_SUS_INVENTED = (2.5, 2.125, 3.875, 3.5, 2.625, 2.875, 3.25, 2.125, 3.75, 2.25)
#: MagicToon Fig. 13 means the paper does NOT print, on :data:`~creator_nb.study.paper_data.MAGICTOON_TLX_SCALE`
#: (performance high = good): below RigMesh's mental demand, effort and frustration, Chromville above
#: MagicToon in mental demand and effort, performance above RigMesh's 7.70.
MAGICTOON_TLX_INVENTED = {
    ("magO", "mental"): 1.62, ("magS", "mental"): 1.81, ("chrS", "mental"): 2.42,
    ("magO", "effort"): 1.55, ("magS", "effort"): 1.70, ("chrS", "effort"): 2.47,
    ("magO", "frustration"): 1.33, ("magS", "frustration"): 1.41, ("chrS", "frustration"): 1.93,
    ("magO", "performance"): 8.60, ("magS", "performance"): 8.84, ("chrS", "performance"): 8.12,
}
# Second and third ranks (not printed): Plackett-Luce log-utilities among the two systems left,
# girls putting RigMesh last, boys preferring RigMesh to Chromville (section 6.4's explanation).
_REST_UTIL = {"female": {"MagicToon": 1.0, "RigMesh": -1.5, "Chromville": 0.8},
              "male": {"MagicToon": 1.0, "RigMesh": 0.6, "Chromville": -0.6}}
# Probability of choosing MagicToon in Q1-Q3 (not printed; Q1 and Q2 only need a majority).
_VOTE = {("female", "Q1"): 0.78, ("male", "Q1"): 0.72, ("female", "Q2"): 0.7, ("male", "Q2"): 0.62,
         ("female", "Q3"): 0.5, ("male", "Q3"): 0.7}
_MAX_DRAWS = 200


def exact_mean_ratings(rng: np.random.Generator, target: float, n: int, lo: float, hi: float, step: float,
                       sd: float, tendency=None, decimals: int = 2) -> np.ndarray:
    """``n`` answers on the scale ``lo, lo + step, ..., hi`` whose mean rounds to ``target``.

    Parameters
    ----------
    rng : numpy.random.Generator
    target : float
        The mean to hit (at ``decimals`` places).
    n : int
        Number of answers.
    lo, hi, step : float
        The scale.
    sd : float
        Spread of the answers before they are moved to the exact sum.
    tendency : (n,) array, optional
        Added to each participant's draw (a person rating everything higher or lower).
    decimals : int
        Places the target is printed to.

    Returns
    -------
    (n,) numpy.ndarray of float
        The answers; ``round(mean, decimals) == target``.

    Raises
    ------
    StudyDataError
        No set of ``n`` answers on that scale has that mean.
    """
    levels = int(round((hi - lo) / step))
    total = int(round((target - lo) * n / step))            # the sum of the answers, in steps above lo
    if not 0 <= total <= levels * n or abs(lo + total * step / n - target) > 0.5 * 10.0 ** -decimals + 1e-9:
        raise StudyDataError(f"No {n} answers on {lo:g}-{hi:g} in steps of {step:g} have the mean {target}.",
                             hint="Use a finer scale or another number of participants.")
    x = target + (0.0 if tendency is None else np.asarray(tendency, float)) + rng.normal(0.0, sd, size=n)
    k = np.clip(np.round((x - lo) / step), 0, levels).astype(int)
    while (d := total - int(k.sum())) != 0:
        room = np.flatnonzero(k < levels) if d > 0 else np.flatnonzero(k > 0)
        pick = rng.choice(room, size=min(abs(d), len(room)), replace=False)
        k[pick] += 1 if d > 0 else -1
    return np.round(lo + k * step, 10)


def _mark(tables: dict) -> dict:
    for df in tables.values():
        df.attrs["simulated"] = True
    return tables


def _ids(n: int) -> list[str]:
    return [f"SIM-{i:02d}" for i in range(1, n + 1)]


def simulate_creator(seed: int = 2024, n: int = paper_data.CREATOR_STUDY["n"]) -> dict[str, pd.DataFrame]:
    """A CREATOR-like study: TLX (1-5) after T1-T3 and SUS at the end.

    Parameters
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`; the same seed gives the same data.
    n : int
        Number of participants (the report's 8; with another n the means are the
        nearest multiples of 1/n, and the claims are still checked).

    Returns
    -------
    dict
        ``"tlx"``: participant, task, six dimensions (integers 1-5; performance high =
        good, as CREATOR's discussion reads it); ``"sus"``: participant, sus1..sus10.

    Raises
    ------
    StudyDataError
        With this ``n`` the invented means break one of the report's statements.
    """
    rng = np.random.default_rng(seed)
    ids = _ids(n)
    person = rng.normal(0, 0.4, size=n)  # a participant's general tendency
    snap = (lambda m: round(round(m * n) / n, 6))
    tlx = []
    for task in CREATOR_TASKS:
        block = pd.DataFrame({"participant": ids, "task": task})
        for dim, mu in zip(TLX_DIMENSIONS, CREATOR_TLX_INVENTED[task]):
            tend = -person if dim == "performance" else person
            block[dim] = exact_mean_ratings(rng, snap(mu), n, 1, 5, 1, 0.7, tend, decimals=6).astype(int)
        tlx.append(block)
    sus = pd.DataFrame({"participant": ids})
    for col, mu in zip(SUS_COLUMNS, CREATOR_SUS_INVENTED):
        sign = 1 if int(col[3:]) % 2 else -1  # a positive attitude raises odd, lowers even items
        sus[col] = exact_mean_ratings(rng, snap(mu), n, 1, 5, 1, 0.8, sign * person, decimals=6).astype(int)
    tables = {"tlx": pd.concat(tlx, ignore_index=True), "sus": sus}
    tables["tlx"].attrs["scale"] = "1-5"
    _mark(tables)
    failed = [c.key for c in check_claims(summarize_creator(tables), paper_data.CREATOR_CLAIMS) if not c.holds]
    if failed:
        raise StudyDataError(f"With {n} participants the simulated CREATOR study breaks: {', '.join(failed)}.",
                             hint="Use the report's 8 participants.")
    return tables


def _magictoon_rankings(rng, people, counts):
    """Fig. 16's first ranks exactly, the rest drawn (Plackett-Luce among the two systems left)."""
    rows = []
    for q in ("Q4", "Q5"):
        for g, grp in people.groupby("gender", sort=False):
            firsts = [s for s in MAGICTOON_SYSTEMS for _ in range(counts[(q, g, s)])]
            if len(firsts) != len(grp):
                raise StudyDataError(f"Fig. 16 has {len(firsts)} {g} children for {q}; the simulation {len(grp)}.",
                                     hint="Use the paper's group sizes (25 female, 18 male).")
            for pid, i in zip(grp["participant"], rng.permutation(len(firsts))):
                first = firsts[i]
                rest = [s for s in MAGICTOON_SYSTEMS if s != first]
                noisy = np.array([_REST_UTIL[g][s] for s in rest]) + rng.gumbel(size=2)
                order = [first] + [rest[i] for i in np.argsort(-noisy)]
                rows += [{"participant": pid, "gender": g, "question": q, "option": s, "rank": r}
                         for r, s in enumerate(order, start=1)]
    return pd.DataFrame(rows)


def _magictoon_votes(rng, people):
    rows = []
    for q in MAGICTOON_QUESTIONS:
        if not isinstance(q, ChoiceQuestion):
            continue
        other = next(o for o in q.options if o != "MagicToon")
        for pid, g in people[["participant", "gender"]].itertuples(index=False):
            pick = "MagicToon" if rng.random() < _VOTE[(g, q.key)] else other
            rows.append({"participant": pid, "gender": g, "question": q.key, "choice": pick})
    return pd.DataFrame(rows)


def simulate_magictoon(seed: int = 2024, n_female: int = paper_data.MAGICTOON_STUDY["female"],
                       n_male: int = paper_data.MAGICTOON_STUDY["male"]) -> dict[str, pd.DataFrame]:
    """A MagicToon-like study that reproduces Figs. 13 and 16's printed numbers.

    Parameters
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    n_female, n_male : int
        Group sizes; the paper's 25 and 18 (Fig. 16's counts need them).

    Returns
    -------
    dict
        ``"participants"`` (participant, gender), ``"tlx"`` (participant, gender,
        task, six dimensions on :data:`~creator_nb.study.paper_data.MAGICTOON_TLX_SCALE`, performance
        high = good), ``"votes"`` (participant, gender, question, choice), ``"rankings"``
        (participant, gender, question, option, rank).

    Raises
    ------
    StudyDataError
        Other group sizes than the paper's.
    """
    rng = np.random.default_rng(seed)
    n = n_female + n_male
    people = pd.DataFrame({"participant": _ids(n),
                           "gender": rng.permutation(["female"] * n_female + ["male"] * n_male)})
    lo, hi, step = paper_data.MAGICTOON_TLX_SCALE
    person = rng.normal(0, 0.3, size=n)
    means = {**MAGICTOON_TLX_INVENTED, **paper_data.MAGICTOON_TLX_PRINTED}
    tlx = []
    for task in MAGICTOON_TASKS:
        block = people.assign(task=task)
        for dim in TLX_DIMENSIONS:
            tend = -person if dim == "performance" else person
            block[dim] = exact_mean_ratings(rng, means[(task, dim)], n, lo, hi, step, 0.8, tend)
        tlx.append(block)
    counts = paper_data.magictoon_first_rank_counts()
    claims = [c for c in paper_data.MAGICTOON_CLAIMS if c.consistent]
    tlx = pd.concat(tlx, ignore_index=True)
    for _ in range(_MAX_DRAWS):
        tables = {"participants": people, "tlx": tlx, "votes": _magictoon_votes(rng, people),
                  "rankings": _magictoon_rankings(rng, people, counts)}
        if all(c.holds for c in check_claims(summarize_magictoon(tables), claims)):
            break
    else:  # pragma: no cover - the utilities above make a redraw rare
        raise StudyDataError(f"No draw in {_MAX_DRAWS} satisfied MagicToon's statements.")
    tables["tlx"].attrs["scale"] = "0-10"
    return _mark(tables)


def summarize_creator(tables: dict) -> dict:
    """What CREATOR's Figs. 12-13 show, from a study's tables.

    Returns
    -------
    dict
        ``tlx_mean`` (task x dimension DataFrame), ``sus_item_mean`` and
        ``sus_contribution`` (item -> mean), ``sus_mean`` (mean SUS score).
    """
    from creator_nb.study.scoring import sus_contributions, sus_scores
    sus = tables["sus"]
    return {"tlx_mean": tables["tlx"].groupby("task")[list(TLX_DIMENSIONS)].mean(),
            "sus_item_mean": sus[list(SUS_COLUMNS)].mean().to_dict(),
            "sus_contribution": sus_contributions(sus)[list(SUS_COLUMNS)].mean().to_dict(),
            "sus_mean": float(sus_scores(sus)["sus"].mean())}


def summarize_magictoon(tables: dict) -> dict:
    """What MagicToon's Figs. 13-16 show, from a study's tables.

    Returns
    -------
    dict
        ``tlx_mean`` (task x dimension), ``first_percent`` ((question, gender, system)
        -> % of the group, 1 decimal), ``first_count`` (same keys -> children),
        ``first_share`` ((question, system) -> share of all), ``vote_share``
        ((question, answer) -> share of all), ``score_mean`` ((question, gender,
        system) -> mean ranking score).
    """
    from creator_nb.study.scoring import first_rank_shares, ranking_scores, vote_shares
    first = first_rank_shares(tables["rankings"], by="gender")
    overall = first_rank_shares(tables["rankings"])
    votes = vote_shares(tables["votes"])
    scores = ranking_scores(tables["rankings"]).groupby(["question", "gender", "option"])["score"].mean()
    return {"tlx_mean": tables["tlx"].groupby("task")[list(TLX_DIMENSIONS)].mean(),
            "first_percent": {(r.question, r.gender, r.answer): round(100 * r.share, 1) for r in first.itertuples()},
            "first_count": {(r.question, r.gender, r.answer): int(r.count) for r in first.itertuples()},
            "first_share": {(r.question, r.answer): r.share for r in overall.itertuples()},
            "vote_share": {(r.question, r.answer): r.share for r in votes.itertuples()},
            "score_mean": scores.to_dict()}


def check_claims(summary: dict, claims) -> list:
    """Each claim with whether it holds on ``summary``.

    Parameters
    ----------
    summary : dict
        From :func:`summarize_creator` or :func:`summarize_magictoon`.
    claims : sequence of :class:`~creator_nb.study.paper_data.Claim`

    Returns
    -------
    list of types.SimpleNamespace
        ``key``, ``quote``, ``source``, ``reading``, ``consistent``, ``holds`` (bool).
    """
    from types import SimpleNamespace
    return [SimpleNamespace(key=c.key, quote=c.quote, source=c.source, reading=c.reading,
                            consistent=c.consistent, holds=bool(c.test(summary))) for c in claims]
