"""Known values of SUS and TLX scoring, computed by hand in each test."""
import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings, strategies as st

from creator_nb.errors import StudyDataError
from creator_nb.study import (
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
from creator_nb.study.instruments import TLX_DIMENSIONS, TLX_PAIRS, pair_column


def sus_frame(rows):
    return pd.DataFrame([{"participant": f"P{i}", **{f"sus{j + 1}": v for j, v in enumerate(r)}}
                         for i, r in enumerate(rows)])


def test_sus_neutral_best_worst():
    best = [5, 1] * 5
    worst = [1, 5] * 5
    out = sus_scores(sus_frame([[3] * 10, best, worst]))
    assert out["sus"].tolist() == [50.0, 100.0, 0.0]


def test_sus_by_hand():
    answers = [4, 2, 5, 1, 3, 2, 4, 2, 5, 3]
    # odd items x-1: 3+4+2+3+4 = 16; even items 5-x: 3+4+3+3+2 = 15; (16+15)*2.5
    assert sus_scores(sus_frame([answers]))["sus"].iloc[0] == pytest.approx(77.5)
    contrib = sus_contributions(sus_frame([answers]))
    assert contrib.loc[0, "sus1"] == 3 and contrib.loc[0, "sus2"] == 3 and contrib.loc[0, "sus10"] == 2


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(1, 5), min_size=10, max_size=10))
def test_sus_property_range_and_step(answers):
    score = sus_scores(sus_frame([answers]))["sus"].iloc[0]
    assert 0 <= score <= 100 and (score / 2.5) == int(score / 2.5)
    # flipping every answer (x -> 6 - x) mirrors the score around 50
    flipped = sus_scores(sus_frame([[6 - a for a in answers]]))["sus"].iloc[0]
    assert score + flipped == pytest.approx(100)


def test_sus_out_of_range_names_cell():
    df = sus_frame([[3] * 10, [3] * 9 + [6]])
    with pytest.raises(StudyDataError, match=r"row 1, column 'sus10': 6"):
        sus_scores(df)


def test_sus_grades_and_adjectives():
    assert sus_grade(84.1) == "A+" and sus_grade(84.0) == "A" and sus_grade(68) == "C"
    assert sus_grade(51.6) == "F" and sus_grade(51.7) == "D" and sus_grade(100) == "A+"
    assert list(sus_grade(pd.Series([0, 72.5, 74.1]))) == ["F", "C+", "B"]
    # midpoint between OK (50.9) and Good (71.4) is 61.15
    assert sus_adjective(61.1) == "OK" and sus_adjective(61.2) == "Good"
    assert sus_adjective(0) == "Worst imaginable" and sus_adjective(100) == "Best imaginable"
    assert list(sus_acceptability([49.9, 50, 70, 70.1])) == ["not acceptable", "marginal", "marginal",
                                                              "acceptable"]
    with pytest.raises(StudyDataError):
        sus_grade(101)


def tlx_frame():
    return pd.DataFrame({"participant": ["A", "A", "B"], "task": ["T1", "T2", "T1"],
                         "mental": [70, 40, 0], "physical": [20, 10, 0], "temporal": [50, 30, 0],
                         "performance": [30, 20, 100], "effort": [60, 50, 0], "frustration": [40, 10, 0]})


def test_raw_tlx_by_hand():
    out = tlx_scores(tlx_frame())
    assert out["raw_tlx"].tolist() == pytest.approx([270 / 6, 160 / 6, 100 / 6])
    rev = tlx_scores(tlx_frame(), reverse_performance=True)
    # performance 30 -> 70 on 0-100: (270 - 30 + 70) / 6
    assert rev["raw_tlx"].iloc[0] == pytest.approx(310 / 6)
    assert rev["raw_tlx"].iloc[2] == pytest.approx(0)


def test_raw_tlx_1_to_5_reversal():
    df = pd.DataFrame({"participant": ["A"], **{d: [2] for d in TLX_DIMENSIONS}})
    df["performance"] = 5
    assert tlx_scores(df)["raw_tlx"].iloc[0] == pytest.approx(15 / 6)
    assert tlx_scores(df, reverse_performance=True)["raw_tlx"].iloc[0] == pytest.approx(11 / 6)


def pairs_row(pid, winner_order):
    """Choices where the dimension earlier in winner_order always wins."""
    rank = {d: i for i, d in enumerate(winner_order)}
    row = {"participant": pid}
    for a, b in TLX_PAIRS:
        row[pair_column(a, b)] = a if rank[a] < rank[b] else b
    return row


def test_weighted_tlx_by_hand():
    order = ["mental", "effort", "temporal", "frustration", "performance", "physical"]
    pairs = pd.DataFrame([pairs_row("A", order)])
    w = tlx_weights(pairs)
    assert [w.loc[0, d] for d in order] == [5, 4, 3, 2, 1, 0]
    ratings = pd.DataFrame({"participant": ["A"], "mental": [70], "physical": [20], "temporal": [50],
                            "performance": [30], "effort": [60], "frustration": [40]})
    expected = (5 * 70 + 4 * 60 + 3 * 50 + 2 * 40 + 1 * 30 + 0 * 20) / 15
    assert tlx_scores(ratings, weighted=True, weights=w)["weighted_tlx"].iloc[0] == pytest.approx(expected)
    both = ratings.merge(pairs, on="participant")  # pairs in the same table
    assert tlx_scores(both, weighted=True)["weighted_tlx"].iloc[0] == pytest.approx(expected)


def test_weighted_tlx_errors():
    ratings = tlx_frame()
    with pytest.raises(StudyDataError, match="pairwise"):
        tlx_scores(ratings, weighted=True)
    w = tlx_weights(pd.DataFrame([pairs_row("A", list(TLX_DIMENSIONS))]))
    with pytest.raises(StudyDataError, match="No pairwise weights for: B"):
        tlx_scores(ratings, weighted=True, weights=w)


def rankings():
    return pd.DataFrame({"participant": ["a"] * 3 + ["b"] * 3 + ["c"] * 3, "question": "Q5",
                         "option": ["M", "R", "C"] * 3, "rank": [1, 2, 3, 1, 3, 2, 3, 2, 1],
                         "gender": ["f"] * 6 + ["m"] * 3})


def test_ranking_scores_321():
    out = ranking_scores(rankings())
    assert out["score"].tolist() == [3, 2, 1, 3, 1, 2, 1, 2, 3]
    assert out.groupby("option")["score"].mean()["M"] == pytest.approx(7 / 3)


def test_ranking_rejects_ties():
    bad = rankings()
    bad.loc[1, "rank"] = 1
    with pytest.raises(StudyDataError, match="participant a, Q5"):
        ranking_scores(bad)


def test_first_rank_shares_by_group():
    out = first_rank_shares(rankings(), by="gender").set_index(["gender", "answer"])
    assert out.loc[("f", "M"), "share"] == 1.0 and out.loc[("f", "C"), "count"] == 0
    assert out.loc[("m", "C"), "share"] == 1.0 and out.loc[("m", "C"), "n"] == 1


def test_vote_shares_with_zero_counts():
    votes = pd.DataFrame({"participant": list("abcd"), "question": "Q1", "choice": ["M", "M", "R", "M"],
                          "gender": ["f", "f", "m", "m"]})
    out = vote_shares(votes, by="gender").set_index(["gender", "answer"])
    assert out.loc[("f", "R"), "count"] == 0 and out.loc[("f", "M"), "share"] == 1.0
    assert out.loc[("m", "M"), "share"] == 0.5
    assert vote_shares(votes).set_index("answer").loc["M", "share"] == 0.75


def test_ranking_score_bounds():
    assert ranking_score_bounds(0.5) == pytest.approx((2.0, 2.5))
    assert ranking_score_bounds(1.0) == pytest.approx((3.0, 3.0))
    assert ranking_score_bounds(0.0) == pytest.approx((1.0, 2.0))


def test_cronbach_alpha_by_hand():
    items = pd.DataFrame({"a": [1, 2, 3, 4], "b": [2, 3, 3, 5], "c": [1, 3, 4, 4]})
    k = 3
    item_var = sum(np.var(items[c], ddof=1) for c in items)
    total_var = np.var(items.sum(axis=1), ddof=1)
    assert cronbach_alpha(items) == pytest.approx(k / (k - 1) * (1 - item_var / total_var))
    same = pd.DataFrame({"a": [1, 2, 3], "b": [1, 2, 3]})
    assert cronbach_alpha(same) == pytest.approx(1.0)
    with pytest.raises(StudyDataError):
        cronbach_alpha(pd.DataFrame({"a": [1, 2]}))
