"""Simulated study data with a fixed seed, for trying the analysis end to end.

The numbers are invented (SIMULATED), shaped only loosely after what the papers
describe: CREATOR's T3 raises mental and physical demand and effort; MagicToon's
RigMesh task is the most demanding and girls rank Chromville first more often.
Every table has ``attrs["simulated"] = True`` and participant ids ``SIM-..``.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from creator_nb.study.instruments import (
    CREATOR_TASKS,
    MAGICTOON_QUESTIONS,
    MAGICTOON_SYSTEMS,
    MAGICTOON_TASKS,
    SUS_COLUMNS,
    TLX_DIMENSIONS,
    ChoiceQuestion,
)

__all__ = ["SIMULATED_LABEL", "simulate_creator", "simulate_magictoon"]

#: Put this in every title of a plot of simulated data.
SIMULATED_LABEL = "SIMULATED DATA"

# Latent means on the 1-5 form, dimension order as TLX_DIMENSIONS.
_CREATOR_TLX = {
    "T1": (2.3, 1.6, 1.8, 4.1, 2.4, 1.6),
    "T2": (2.4, 1.5, 1.7, 4.0, 2.5, 1.7),
    "T3": (3.3, 2.8, 2.0, 3.6, 3.2, 2.0),
}
# Latent SUS item means (1-5): positive items near 4, negative near 2, Q1/Q4/Q5 weaker.
_CREATOR_SUS = (3.1, 2.0, 4.1, 2.9, 3.2, 2.1, 4.2, 1.9, 4.0, 1.8)
# MagicToon latent TLX means on 0-100.
_MAGICTOON_TLX = {
    "rigO": (60, 45, 40, 45, 60, 45),
    "magO": (30, 20, 20, 20, 30, 20),
    "magS": (30, 18, 22, 20, 30, 20),
    "chrS": (40, 45, 40, 30, 45, 30),
}
# Plackett-Luce log-utilities of (MagicToon, RigMesh, Chromville) by gender and question.
_UTIL = {
    ("female", "Q4"): (1.3, 0.0, 0.7), ("male", "Q4"): (1.4, 0.0, 0.0),
    ("female", "Q5"): (1.8, 0.0, 1.7), ("male", "Q5"): (0.8, 0.2, 0.0),
}
# Probability of choosing MagicToon in Q1-Q3 by gender.
_VOTE = {("female", "Q1"): 0.8, ("male", "Q1"): 0.7, ("female", "Q2"): 0.75, ("male", "Q2"): 0.6,
         ("female", "Q3"): 0.55, ("male", "Q3"): 0.7}


def _ordinal(rng, mean, n, lo, hi, sd, step=1):
    x = rng.normal(mean, sd, size=n)
    return np.clip(np.round((x - lo) / step) * step + lo, lo, hi)


def _mark(tables: dict) -> dict:
    for df in tables.values():
        df.attrs["simulated"] = True
    return tables


def _ids(n: int) -> list[str]:
    return [f"SIM-{i:02d}" for i in range(1, n + 1)]


def simulate_creator(seed: int = 2024, n: int = 8) -> dict[str, pd.DataFrame]:
    """A CREATOR-like study: TLX (1-5) after T1-T3 and SUS at the end.

    Parameters
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`; the same seed gives the same data.
    n : int
        Number of participants.

    Returns
    -------
    dict
        ``"tlx"``: participant, task, six dimensions (integers 1-5; performance high =
        good, as CREATOR's discussion reads it); ``"sus"``: participant, sus1..sus10.
    """
    rng = np.random.default_rng(seed)
    ids = _ids(n)
    person = rng.normal(0, 0.4, size=n)  # a participant's general tendency
    tlx = []
    for task in CREATOR_TASKS:
        block = pd.DataFrame({"participant": ids, "task": task})
        for dim, mu in zip(TLX_DIMENSIONS, _CREATOR_TLX[task]):
            block[dim] = _ordinal(rng, mu + person, n, 1, 5, 0.6).astype(int)
        tlx.append(block)
    sus = pd.DataFrame({"participant": ids})
    for col, mu in zip(SUS_COLUMNS, _CREATOR_SUS):
        sign = 1 if int(col[3:]) % 2 else -1  # a positive attitude raises odd, lowers even items
        sus[col] = _ordinal(rng, mu + sign * person, n, 1, 5, 0.7).astype(int)
    tables = {"tlx": pd.concat(tlx, ignore_index=True), "sus": sus}
    tables["tlx"].attrs["scale"] = "1-5"
    return _mark(tables)


def simulate_magictoon(seed: int = 2024, n_female: int = 25, n_male: int = 18) -> dict[str, pd.DataFrame]:
    """A MagicToon-like study: TLX (0-100) for four tasks, votes Q1-Q3, rankings Q4-Q5.

    Parameters
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    n_female, n_male : int
        Group sizes (the paper's 25 and 18 by default).

    Returns
    -------
    dict
        ``"participants"`` (participant, gender), ``"tlx"`` (participant, gender,
        task, six dimensions, 0-100 in steps of 5), ``"votes"`` (participant,
        gender, question, choice), ``"rankings"`` (participant, gender, question,
        option, rank).
    """
    rng = np.random.default_rng(seed)
    n = n_female + n_male
    people = pd.DataFrame({"participant": _ids(n),
                           "gender": rng.permutation(["female"] * n_female + ["male"] * n_male)})
    person = rng.normal(0, 8, size=n)
    tlx = []
    for task in MAGICTOON_TASKS:
        block = people.assign(task=task)
        for dim, mu in zip(TLX_DIMENSIONS, _MAGICTOON_TLX[task]):
            block[dim] = _ordinal(rng, mu + person, n, 0, 100, 15, step=5).astype(int)
        tlx.append(block)
    votes, ranks = [], []
    for q in MAGICTOON_QUESTIONS:
        for pid, g in people.itertuples(index=False):
            if isinstance(q, ChoiceQuestion):
                p = _VOTE[(g, q.key)]
                pick = "MagicToon" if rng.random() < p else next(o for o in q.options if o != "MagicToon")
                votes.append({"participant": pid, "gender": g, "question": q.key, "choice": pick})
            else:
                # Plackett-Luce via Gumbel noise: sort utilities + Gumbel, highest first
                noisy = np.asarray(_UTIL[(g, q.key)]) + rng.gumbel(size=len(MAGICTOON_SYSTEMS))
                order = np.argsort(-noisy)
                for rank, idx in enumerate(order, start=1):
                    ranks.append({"participant": pid, "gender": g, "question": q.key,
                                  "option": MAGICTOON_SYSTEMS[idx], "rank": rank})
    tables = {"participants": people, "tlx": pd.concat(tlx, ignore_index=True),
              "votes": pd.DataFrame(votes), "rankings": pd.DataFrame(ranks)}
    tables["tlx"].attrs["scale"] = "0-100"
    return _mark(tables)
