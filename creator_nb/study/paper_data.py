"""Numbers and statements the CREATOR and MagicToon papers print about their user studies.

Declared once, each with its source (section, paragraph, figure), and imported by
:mod:`creator_nb.study.simulate` (which simulates data that reproduces them), by the
notebooks (which draw them beside the simulation) and by the tests (which compare the
simulation's summary statistics with them).

- :data:`MAGICTOON_TLX_PRINTED`: the 12 TLX means of Fig. 13 the text prints.
- :data:`MAGICTOON_FIRST_RANK_PRINTED`: the first-rank percentages of Fig. 16.
- :data:`MAGICTOON_CLAIMS`, :data:`CREATOR_CLAIMS`: statements without numbers
  ("a majority ...", "T3's mental demand increased ..."), each as a test on a
  study's summary (:func:`creator_nb.study.simulate.summarize_magictoon`,
  :func:`~creator_nb.study.simulate.summarize_creator`).
- :data:`NOT_REPRODUCIBLE`: figures whose values the text does not print.

References
----------
- Wang, Shen, Lin et al., *MagicToon: A 2D-to-3D creative cartoon modeling system
  with mobile AR*, IEEE VR 2017: section 6 (user study), 6.4 (results).
- *CREATOR*, project report, section "Usability Study" (Figs. 12-13).
- Bangor, Kortum & Miller (2008), *An empirical evaluation of the System Usability
  Scale* (the report's reference for SUS): "acceptable" above 70.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import pandas as pd

from creator_nb.study.instruments import MAGICTOON_SYSTEMS, MAGICTOON_TASKS, TLX_DIMENSIONS
from creator_nb.study.scoring import BANGOR_ADJECTIVES

__all__ = [
    "CREATOR_STUDY",
    "MAGICTOON_STUDY",
    "MAGICTOON_TLX_PRINTED",
    "MAGICTOON_TLX_SOURCE",
    "MAGICTOON_TLX_SCALE",
    "MAGICTOON_FIRST_RANK_PRINTED",
    "MAGICTOON_FIRST_RANK_SOURCE",
    "Claim",
    "MAGICTOON_CLAIMS",
    "CREATOR_CLAIMS",
    "SUS_ACCEPTABLE_ABOVE",
    "magictoon_tlx_means",
    "magictoon_first_rank_percent",
    "magictoon_first_rank_counts",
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
    "tlx_scale": None,  # not stated; see MAGICTOON_TLX_SCALE
    "source": "MagicToon section 6.2 (participants), 6.3 (tasks, questions), 6.4 (results)",
}

#: MagicToon Fig. 13: the TLX means section 6.4 prints, (task, dimension) -> M.
MAGICTOON_TLX_PRINTED: dict[tuple[str, str], float] = {
    ("rigO", "physical"): 2.28, ("chrS", "physical"): 2.28,
    ("magO", "physical"): 1.46, ("magS", "physical"): 1.25,
    ("rigO", "temporal"): 1.86, ("chrS", "temporal"): 1.88,
    ("magO", "temporal"): 1.30, ("magS", "temporal"): 1.39,
    ("rigO", "mental"): 2.91, ("rigO", "effort"): 2.81,
    ("rigO", "frustration"): 2.14, ("rigO", "performance"): 7.70,
}
MAGICTOON_TLX_SOURCE = ("MagicToon section 6.4, the paragraphs on Fig. 13 (physical and temporal demand "
                        "of all tasks; 'RigMesh also showed much higher values in mental demand ...')")

#: The scale the simulation uses for MagicToon's TLX: ``(low, high, step)``. ASSUMED, not printed:
#: the paper does not state it; its means run from 1.25 to 7.70 (performance), so the scale
#: reaches at least 7.70, and 1.25, 1.39 and 1.46 are no mean of 43 whole-number answers
#: (k / 43 never rounds to them), so the answers are finer than whole points. A 0-10 line read
#: to 0.1 (the TLX's 0-100 line, divided by ten) fits every printed mean.
MAGICTOON_TLX_SCALE: tuple[float, float, float] = (0.0, 10.0, 0.1)

#: MagicToon Fig. 16: percentage of each gender ranking a system first, (question, gender, system) -> %.
#: Q4 MagicToon is not printed; it is the rest of each group (:func:`magictoon_first_rank_percent`).
MAGICTOON_FIRST_RANK_PRINTED: dict[tuple[str, str, str], float] = {
    ("Q4", "female", "Chromville"): 32.0, ("Q4", "female", "RigMesh"): 16.0,
    ("Q4", "male", "Chromville"): 16.7, ("Q4", "male", "RigMesh"): 16.7,
    ("Q5", "female", "MagicToon"): 48.0, ("Q5", "female", "Chromville"): 44.0,
    ("Q5", "female", "RigMesh"): 8.0,
    ("Q5", "male", "RigMesh"): 27.8, ("Q5", "male", "Chromville"): 22.2,
    ("Q5", "male", "MagicToon"): 50.0,
}
MAGICTOON_FIRST_RANK_SOURCE = "MagicToon section 6.4, the paragraph on Fig. 16 ('In Q4, nearly twice as many ...')"

#: SUS scores above this are "acceptable" (Bangor, Kortum & Miller 2008, the CREATOR report's SUS reference).
SUS_ACCEPTABLE_ABOVE = 70.0
#: Mean SUS of Bangor, Kortum & Miller's (2009) participants who called a system "OK" and "Good".
SUS_OK_MEAN, SUS_GOOD_MEAN = (dict(BANGOR_ADJECTIVES)[a] for a in ("OK", "Good"))


@dataclass(frozen=True)
class Claim:
    """A statement a paper makes without a number, as a test on a study's summary.

    Parameters
    ----------
    key : str
        Short id.
    quote : str
        The paper's words.
    source : str
        Section / figure.
    reading : str
        How the statement is read as a test (the part that is ours).
    test : callable
        ``test(summary) -> bool`` on the dict of :func:`creator_nb.study.simulate.summarize_magictoon`
        or :func:`~creator_nb.study.simulate.summarize_creator`.
    consistent : bool
        False where the paper's own printed numbers contradict the statement; the
        simulation then reproduces the numbers, and the claim is reported as failing.
    """

    key: str
    quote: str
    source: str
    reading: str
    test: Callable[[dict], bool]
    consistent: bool = True


def _tlx(s, task, dim):
    return s["tlx_mean"].loc[task, dim]


_OTHERS = ("magO", "magS", "chrS")
_MT = "MagicToon section 6.4"

#: MagicToon's statements about Figs. 13-16 that carry no number.
MAGICTOON_CLAIMS: tuple[Claim, ...] = (
    Claim("rigmesh-most-demanding",
          "RigMesh also showed much higher values in mental demand (M = 2.91), effort (M = 2.81) and "
          "frustration (M = 2.14) values and lower value in performance (M = 7.70) compared with MagicToon "
          "and Chromville.", f"{_MT}, Fig. 13",
          "rigO's mental, effort and frustration means exceed every other task's; its performance is the lowest",
          lambda s: all(_tlx(s, "rigO", d) > _tlx(s, t, d) for d in ("mental", "effort", "frustration")
                        for t in _OTHERS) and all(_tlx(s, "rigO", "performance") < _tlx(s, t, "performance")
                                                  for t in _OTHERS)),
    Claim("chromville-above-magictoon",
          "... which increased the physical and mental demand as well as temporal values of Chromville. "
          "... those subjects gave high effort rates, which increased the mean effort value of Chromville.",
          f"{_MT}, Fig. 13", "chrS's mental demand and effort exceed magO's and magS's",
          lambda s: all(_tlx(s, "chrS", d) > _tlx(s, t, d) for d in ("mental", "effort") for t in ("magO", "magS"))),
    Claim("majority-q1-q2",
          "a majority subjects preferred the drawing input procedure and textured results of MagicToon than "
          "those of RigMesh", f"{_MT}, Fig. 14", "more than half of all 43 chose MagicToon in Q1 and in Q2",
          lambda s: s["vote_share"][("Q1", "MagicToon")] > 0.5 and s["vote_share"][("Q2", "MagicToon")] > 0.5),
    Claim("majority-first-q4",
          "more than 50% subjects considered MagicToon stimulate their creativity the most", f"{_MT}, Fig. 16",
          "more than half of all 43 ranked MagicToon first in Q4",
          lambda s: s["first_share"][("Q4", "MagicToon")] > 0.5),
    Claim("majority-first-q5",
          "... and chose it as their favorite system among the three systems", f"{_MT}, Fig. 16",
          "more than half of all 43 ranked MagicToon first in Q5",
          lambda s: s["first_share"][("Q5", "MagicToon")] > 0.5, consistent=False),
    Claim("female-rigmesh-lowest",
          "As a result, female preferences of RigMesh were much lower than those of the other two systems.",
          f"{_MT}, Figs. 15-16", "girls' mean Q5 ranking score of RigMesh is below the other two systems'",
          lambda s: all(s["score_mean"][("Q5", "female", "RigMesh")] < s["score_mean"][("Q5", "female", o)]
                        for o in ("MagicToon", "Chromville"))),
    Claim("male-rigmesh-over-chromville",
          "so RigMesh was more attractive to them than Chromville.", f"{_MT}, Figs. 15-16",
          "boys' mean Q5 ranking score of RigMesh is above Chromville's",
          lambda s: s["score_mean"][("Q5", "male", "RigMesh")] > s["score_mean"][("Q5", "male", "Chromville")]),
)

_DEMANDS = ("mental", "physical", "temporal", "effort", "frustration")
_CR = "CREATOR report, 'Usability Study', 1.1 Result"

#: CREATOR's statements about Figs. 12-13 (the report prints no number for either).
CREATOR_CLAIMS: tuple[Claim, ...] = (
    Claim("t1-t2-low-to-moderate",
          "for task 1 and task 2, the demands and effort that the participants experienced were low to moderate, "
          "while the performance score are relatively high", f"{_CR}, Fig. 12",
          "T1 and T2: every demand and effort mean at most 3 (moderate) on 1-5; performance at least 3.5",
          lambda s: all(s["tlx_mean"].loc[t, d] <= 3.0 for t in ("T1", "T2") for d in _DEMANDS)
          and all(s["tlx_mean"].loc[t, "performance"] >= 3.5 for t in ("T1", "T2"))),
    Claim("t3-mental-effort-up", "For task 3, the mental demand and effort score has increased.",
          f"{_CR}, Fig. 12", "T3's mental demand and effort exceed T1's and T2's",
          lambda s: all(s["tlx_mean"].loc["T3", d] > s["tlx_mean"].loc[t, d]
                        for d in ("mental", "effort") for t in ("T1", "T2"))),
    Claim("t3-performance-a-little-lower",
          "The performance score has decreased a little in comparison to the previous 2 task",
          f"{_CR}, Fig. 12", "T3's performance is below T1's and T2's, by less than one point",
          lambda s: all(0 < s["tlx_mean"].loc[t, "performance"] - s["tlx_mean"].loc["T3", "performance"] < 1
                        for t in ("T1", "T2"))),
    Claim("t3-physical-up", "The physical demand for task 3 shows a clear increase",
          f"{_CR}, Fig. 12", "T3's physical demand is at least 0.5 above T1's and T2's",
          lambda s: all(s["tlx_mean"].loc["T3", "physical"] - s["tlx_mean"].loc[t, "physical"] >= 0.5
                        for t in ("T1", "T2"))),
    Claim("temporal-low", "The temporal demand for three tasks are low", f"{_CR}, Fig. 12",
          "temporal demand below 2.5 (between 'low' and 'moderate') in every task",
          lambda s: all(s["tlx_mean"].loc[t, "temporal"] < 2.5 for t in ("T1", "T2", "T3"))),
    Claim("sus-easy-items",
          "From the collected data for Q2, Q3, Q8, and Q10, we can conclude that our system is relatively easy "
          "to use for novice user ... The result of Q9 also implies that the participants are satisfied",
          f"{_CR}, Fig. 13", "Q3 and Q9 (positive wording) above 3, Q2, Q8 and Q10 (negative wording) below 3",
          lambda s: all(s["sus_item_mean"][f"sus{i}"] > 3 for i in (3, 9))
          and all(s["sus_item_mean"][f"sus{i}"] < 3 for i in (2, 8, 10))),
    Claim("sus-weak-items",
          "From the results for Q1, Q4 and Q5 and some user feedback, we have realize we need to design the "
          "system workflow in a more novice-user friendly style", f"{_CR}, Fig. 13",
          "each of Q1, Q4, Q5 contributes less to the SUS score than each of Q2, Q3, Q8, Q9, Q10",
          lambda s: max(s["sus_contribution"][f"sus{i}"] for i in (1, 4, 5))
          < min(s["sus_contribution"][f"sus{i}"] for i in (2, 3, 8, 9, 10))),
    Claim("sus-some-issues", "However, the overall SUS result shows that our system still has some issues.",
          f"{_CR}, Fig. 13",
          f"the mean SUS score is not 'acceptable' (at most {SUS_ACCEPTABLE_ABOVE:g}, Bangor et al. 2008) "
          f"and nearer Bangor et al.'s (2009) 'OK' ({SUS_OK_MEAN:g}) than their 'Good' ({SUS_GOOD_MEAN:g})",
          lambda s: s["sus_mean"] <= SUS_ACCEPTABLE_ABOVE and s["sus_mean"] < (SUS_OK_MEAN + SUS_GOOD_MEAN) / 2),
)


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
    (1.25-2.91); the paper does not state the scale (see :data:`MAGICTOON_TLX_SCALE`).
    """
    rows = [{"task": t, "dimension": d, "mean": MAGICTOON_TLX_PRINTED.get((t, d), np.nan)}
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
    printed = MAGICTOON_FIRST_RANK_PRINTED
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


def magictoon_first_rank_counts() -> dict[tuple[str, str, str], int]:
    """Fig. 16 as whole children: (question, gender, system) -> how many ranked it first.

    Returns
    -------
    dict
        Every (Q4/Q5, female/male, system) key; each group's counts add up to its size.
    """
    fr = magictoon_first_rank_percent()
    return {(r.question, r.gender, r.answer): int(r.count) for r in fr.itertuples()}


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
