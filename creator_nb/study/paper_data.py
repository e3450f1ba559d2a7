"""Numbers the CREATOR and MagicToon papers print about their user studies.

Only what the text states is here; every value cites its section.  Figures whose
bars carry no numbers in the text cannot be reproduced and are listed in
:data:`NOT_REPRODUCIBLE`.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from creator_nb.study.instruments import MAGICTOON_SYSTEMS, MAGICTOON_TASKS, TLX_DIMENSIONS

__all__ = [
    "CREATOR_STUDY",
    "MAGICTOON_STUDY",
    "magictoon_tlx_means",
    "magictoon_first_rank_percent",
    "NOT_REPRODUCIBLE",
]

#: CREATOR report, section "Usability Study": participants, tasks and scales.
#: Note: the text says 8 participants "which includes 3 male and 4 female" (7).
CREATOR_STUDY = {
    "n": 8, "male": 3, "female": 4, "age": (21, 30), "tasks": ("T1", "T2", "T3"),
    "tlx_scale": "1-5", "sus_scale": "1-5",
    "source": "CREATOR report, 'Usability Study' / 'Procedural'; Figs. 12-13",
}

#: MagicToon paper, section 6.2-6.3.
MAGICTOON_STUDY = {
    "n": 43, "male": 18, "female": 25, "age": (10, 13), "tasks": MAGICTOON_TASKS,
    "tlx_scale": None,  # not stated; the printed means (1.25-2.91, performance 7.70) suggest >= 1-10
    "source": "MagicToon section 6.2 (participants), 6.3 (tasks, questions), 6.4 (results)",
}

# MagicToon section 6.4, the paragraphs on Fig. 13: (task, dimension) -> M.
_MAGICTOON_TLX = {
    ("rigO", "physical"): 2.28, ("chrS", "physical"): 2.28,
    ("magO", "physical"): 1.46, ("magS", "physical"): 1.25,
    ("rigO", "temporal"): 1.86, ("chrS", "temporal"): 1.88,
    ("magO", "temporal"): 1.30, ("magS", "temporal"): 1.39,
    ("rigO", "mental"): 2.91, ("rigO", "effort"): 2.81,
    ("rigO", "frustration"): 2.14, ("rigO", "performance"): 7.70,
}


def magictoon_tlx_means() -> pd.DataFrame:
    """MagicToon Fig. 13: the TLX means its text prints (12 of 24), NaN elsewhere.

    Returns
    -------
    pandas.DataFrame
        Columns ``task``, ``dimension``, ``mean`` (4 tasks x 6 dimensions);
        ``mean`` is NaN where the paper gives no number.

    Notes
    -----
    Section 6.4 prints physical and temporal demand for all four tasks and
    mental demand, effort, frustration and performance for RigMesh (rigO) only.
    Performance M = 7.70 is on a different footing from the other values
    (1.25-2.91); the paper does not state the scale.
    """
    rows = [{"task": t, "dimension": d, "mean": _MAGICTOON_TLX.get((t, d), np.nan)}
            for t in MAGICTOON_TASKS for d in TLX_DIMENSIONS]
    return pd.DataFrame(rows)


def magictoon_first_rank_percent() -> pd.DataFrame:
    """MagicToon Fig. 16: percentage of each gender ranking each system first in Q4 and Q5.

    Returns
    -------
    pandas.DataFrame
        Columns ``question``, ``gender``, ``answer`` (system), ``percent``,
        ``count`` (percent x group size, rounded), ``n``, ``derived`` (True where
        the paper prints no number and the count is the group size minus the two
        printed counts: Q4 MagicToon).

    Notes
    -----
    Section 6.4: "In Q4, nearly twice as many female subjects gave the highest
    ranking to Chromville (P = 32.0%) as RigMesh (P = 16.0%), however the
    percentages of male were the same (P = 16.7%). In Q5 ... MagicToon (48.0%)
    and Chromville (44.0%) ... RigMesh (8.0%) from female ... male ... RigMesh
    (27.8%) and Chromville (22.2%) ... MagicToon (50%)."  Groups: 25 female, 18 male.
    """
    printed = {
        ("Q4", "female", "Chromville"): 32.0, ("Q4", "female", "RigMesh"): 16.0,
        ("Q4", "male", "Chromville"): 16.7, ("Q4", "male", "RigMesh"): 16.7,
        ("Q5", "female", "MagicToon"): 48.0, ("Q5", "female", "Chromville"): 44.0,
        ("Q5", "female", "RigMesh"): 8.0,
        ("Q5", "male", "RigMesh"): 27.8, ("Q5", "male", "Chromville"): 22.2,
        ("Q5", "male", "MagicToon"): 50.0,
    }
    sizes = {"female": MAGICTOON_STUDY["female"], "male": MAGICTOON_STUDY["male"]}
    rows = []
    for q in ("Q4", "Q5"):
        for g, n in sizes.items():
            known = {s: printed[(q, g, s)] for s in MAGICTOON_SYSTEMS if (q, g, s) in printed}
            counts = {s: int(round(p / 100 * n)) for s, p in known.items()}
            for s in MAGICTOON_SYSTEMS:
                derived = s not in known
                count = n - sum(counts.values()) if derived else counts[s]
                pct = round(100.0 * count / n, 1) if derived else known[s]
                rows.append({"question": q, "gender": g, "answer": s, "percent": pct,
                             "count": count, "n": n, "derived": derived})
    return pd.DataFrame(rows)


#: Figures of the two papers whose values the text does not print.
NOT_REPRODUCIBLE = {
    "CREATOR Fig. 12": "Mean NASA-TLX per dimension and task: a bar chart only; the text describes "
                       "trends (T3 higher mental demand, effort and physical demand) but prints no value.",
    "CREATOR Fig. 13": "Mean SUS per item: a bar chart only; no item mean and no overall SUS score is printed.",
    "MagicToon Fig. 13 (partly)": "12 of the 24 TLX means are printed (section 6.4); the other 12 are not.",
    "MagicToon Fig. 14": "Vote results of Q1-Q3: the text only says 'a majority' preferred MagicToon; no counts.",
    "MagicToon Fig. 15": "Mean ranking scores of Q4-Q5: not printed. With only first-rank shares known, "
                         "each mean lies in [1 + 2f, 2 + f] (f = first-rank share); see ranking_score_bounds.",
}
