"""Questionnaire instruments: NASA-TLX, SUS and custom preference/ranking questions.

The item texts, scale anchors and canonical column names every other module of
:mod:`creator_nb.study` uses.  Pure data and a few small helpers; no I/O.

References
----------
- Hart, S. G., & Staveland, L. E. (1988). Development of NASA-TLX (Task Load
  Index). *Advances in Psychology* 52, 139-183 (the six scales, the 15 pairwise
  comparisons and the weighted score).
- Brooke, J. (1996). SUS: a "quick and dirty" usability scale (the ten items).
- CREATOR report, section "Usability Study" (TLX on a 1-5 form, SUS Q1-Q10).
- MagicToon paper, section 6.3 (TLX per task, preference questions Q1-Q5).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from itertools import combinations

__all__ = [
    "TLX_DIMENSIONS",
    "TLX_LABELS",
    "TLX_DESCRIPTIONS",
    "TLX_PAIRS",
    "TLX_SCALES",
    "TLX_TEXT_LABELS",
    "SUS_ITEMS",
    "SUS_COLUMNS",
    "LIKERT_AGREE_5",
    "ChoiceQuestion",
    "RankingQuestion",
    "MAGICTOON_SYSTEMS",
    "MAGICTOON_TASKS",
    "MAGICTOON_QUESTIONS",
    "CREATOR_TASKS",
    "pair_column",
]

#: Canonical column names of the six NASA-TLX scales, in Hart & Staveland's order.
TLX_DIMENSIONS: tuple[str, ...] = (
    "mental", "physical", "temporal", "performance", "effort", "frustration",
)

#: Display names of the six scales.
TLX_LABELS: dict[str, str] = {
    "mental": "Mental demand",
    "physical": "Physical demand",
    "temporal": "Temporal demand",
    "performance": "Performance",
    "effort": "Effort",
    "frustration": "Frustration",
}

#: The question each scale asks (NASA TLX paper-and-pencil form).
TLX_DESCRIPTIONS: dict[str, str] = {
    "mental": "How mentally demanding was the task?",
    "physical": "How physically demanding was the task?",
    "temporal": "How hurried or rushed was the pace of the task?",
    "performance": "How successful were you in accomplishing what you were asked to do?",
    "effort": "How hard did you have to work to accomplish your level of performance?",
    "frustration": "How insecure, discouraged, irritated, stressed, and annoyed were you?",
}

#: The forms: the original 0-100 scale in 5-point steps (21 marks), the 1-5 form CREATOR
#: used ("1 - very low to 5 - very high"), and a 0-10 line read to 0.1 (the scale the
#: simulation assumes for MagicToon, whose paper prints means of 1.25-7.70 and no scale).
TLX_SCALES: dict[str, tuple[float, float, float]] = {
    "0-100": (0, 100, 5),
    "1-5": (1, 5, 1),
    "0-10": (0.0, 10.0, 0.1),
}

#: Text labels of the 1-5 TLX form, for reading exports that store words.
TLX_TEXT_LABELS: dict[str, int] = {
    "very low": 1, "low": 2, "moderate": 3, "medium": 3, "neutral": 3,
    "high": 4, "very high": 5,
}

#: The 15 pairwise comparisons of the weighted TLX, each an (a, b) pair of dimensions.
TLX_PAIRS: tuple[tuple[str, str], ...] = tuple(combinations(TLX_DIMENSIONS, 2))


def pair_column(a: str, b: str) -> str:
    """Column name that stores the choice of one TLX pairwise comparison.

    Parameters
    ----------
    a, b : str
        Two TLX dimensions, in :data:`TLX_PAIRS` order.

    Returns
    -------
    str
        ``"a_vs_b"``; its value in a table is the dimension chosen, ``a`` or ``b``.
    """
    return f"{a}_vs_{b}"


#: The ten standard SUS items (Brooke 1996). Odd items are worded positively,
#: even items negatively.
SUS_ITEMS: tuple[str, ...] = (
    "I think that I would like to use this system frequently.",
    "I found the system unnecessarily complex.",
    "I thought the system was easy to use.",
    "I think that I would need the support of a technical person to be able to use this system.",
    "I found the various functions in this system were well integrated.",
    "I thought there was too much inconsistency in this system.",
    "I would imagine that most people would learn to use this system very quickly.",
    "I found the system very cumbersome to use.",
    "I felt very confident using the system.",
    "I needed to learn a lot of things before I could get going with this system.",
)

#: Canonical SUS columns, ``sus1`` .. ``sus10``.
SUS_COLUMNS: tuple[str, ...] = tuple(f"sus{i}" for i in range(1, 11))

#: The five-point agreement scale SUS uses, label -> code; with common variants.
LIKERT_AGREE_5: dict[str, int] = {
    "strongly disagree": 1,
    "disagree": 2,
    "somewhat disagree": 2,
    "neither agree nor disagree": 3,
    "neither agree or disagree": 3,
    "neutral": 3,
    "agree": 4,
    "somewhat agree": 4,
    "strongly agree": 5,
}


@dataclass(frozen=True)
class ChoiceQuestion:
    """A single-choice preference question ("which one do you prefer, A or B?").

    Parameters
    ----------
    key : str
        Short id stored with the answer (``"Q1"``).
    text : str
        The question as the participant reads it.
    options : tuple of str
        The choices, in display order.
    """

    key: str
    text: str
    options: tuple[str, ...]
    kind: str = field(default="choice", init=False)


@dataclass(frozen=True)
class RankingQuestion:
    """Rank all options from best (rank 1) to worst (rank n).

    Scored as in MagicToon (section 6.4): rank 1 earns n points, rank n earns 1,
    so with three systems the scores are 3/2/1.

    Parameters
    ----------
    key : str
        Short id stored with the answer (``"Q4"``).
    text : str
        The question as the participant reads it.
    options : tuple of str
        The things to rank.
    """

    key: str
    text: str
    options: tuple[str, ...]
    kind: str = field(default="ranking", init=False)


#: Tasks of the CREATOR study (its "Procedural" section).
CREATOR_TASKS: tuple[str, ...] = ("T1", "T2", "T3")

#: The three systems MagicToon compared (section 6.1).
MAGICTOON_SYSTEMS: tuple[str, ...] = ("MagicToon", "RigMesh", "Chromville")

#: The four tasks of the MagicToon study (section 6.3).
MAGICTOON_TASKS: tuple[str, ...] = ("rigO", "magO", "magS", "chrS")

#: MagicToon's five additional questions Q1-Q5 (section 6.3).
MAGICTOON_QUESTIONS: tuple[ChoiceQuestion | RankingQuestion, ...] = (
    ChoiceQuestion("Q1", "Which one do you prefer to use to model an object, RigMesh or MagicToon?",
                   ("RigMesh", "MagicToon")),
    ChoiceQuestion("Q2", "Which type of models do you prefer, the detailed but uncolored models "
                         "with RigMesh or the textured but coarse models with MagicToon?",
                   ("RigMesh", "MagicToon")),
    ChoiceQuestion("Q3", "Which one do you prefer to use to get a coloring cartoon scene, "
                         "MagicToon or Chromville?",
                   ("MagicToon", "Chromville")),
    RankingQuestion("Q4", "Rank the three systems according to their supports for your "
                          "imagination and creativity from high to low.", MAGICTOON_SYSTEMS),
    RankingQuestion("Q5", "Rank the three systems according to your preference from high to low.",
                    MAGICTOON_SYSTEMS),
)
