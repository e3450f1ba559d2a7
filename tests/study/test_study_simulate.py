"""The simulated studies reproduce what the papers print (paper_data), for any seed."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from creator_nb.errors import StudyDataError
from creator_nb.study import paper_data, simulate
from creator_nb.study.instruments import MAGICTOON_SYSTEMS, SUS_COLUMNS, TLX_DIMENSIONS
from creator_nb.study.scoring import ranking_score_bounds, sus_acceptability, sus_adjective

seeds = st.integers(0, 2**32 - 1)


@settings(max_examples=8, deadline=None)
@given(seeds)
def test_magictoon_simulation_reproduces_every_printed_number(seed):
    s = simulate.summarize_magictoon(simulate.simulate_magictoon(seed))
    for (task, dim), printed in paper_data.MAGICTOON_TLX_PRINTED.items():   # Fig. 13, to two decimals
        assert round(s["tlx_mean"].loc[task, dim], 2) == pytest.approx(printed), (task, dim)
    for (q, g, system), printed in paper_data.MAGICTOON_FIRST_RANK_PRINTED.items():   # Fig. 16
        assert s["first_percent"][(q, g, system)] == pytest.approx(printed, abs=0.05), (q, g, system)
    assert s["first_count"] == paper_data.magictoon_first_rank_counts()   # the unprinted Q4 MagicToon too
    # Fig. 15 is not printed; the simulated means lie in the range the printed first ranks allow
    counts = paper_data.magictoon_first_rank_counts()
    sizes = {"female": paper_data.MAGICTOON_STUDY["female"], "male": paper_data.MAGICTOON_STUDY["male"]}
    for (q, g, system), mean in s["score_mean"].items():
        lo, hi = ranking_score_bounds(counts[(q, g, system)] / sizes[g])
        assert lo - 1e-9 <= mean <= hi + 1e-9


@settings(max_examples=8, deadline=None)
@given(seeds)
def test_magictoon_simulation_keeps_the_papers_statements(seed):
    s = simulate.summarize_magictoon(simulate.simulate_magictoon(seed))
    for c in simulate.check_claims(s, paper_data.MAGICTOON_CLAIMS):
        assert c.holds == c.consistent, c.key


def test_the_q5_majority_statement_is_contradicted_by_the_printed_percentages():
    # "more than 50% ... chose it as their favorite": Fig. 16 prints 48.0 % of 25 girls and 50 % of 18 boys
    counts = paper_data.magictoon_first_rank_counts()
    q5 = counts[("Q5", "female", "MagicToon")] + counts[("Q5", "male", "MagicToon")]
    q4 = counts[("Q4", "female", "MagicToon")] + counts[("Q4", "male", "MagicToon")]
    n = paper_data.MAGICTOON_STUDY["n"]
    inconsistent = {c.key for c in paper_data.MAGICTOON_CLAIMS if not c.consistent}
    assert (q5 / n <= 0.5) == ("majority-first-q5" in inconsistent)
    assert (q4 / n > 0.5) == ("majority-first-q4" not in inconsistent)


@settings(max_examples=8, deadline=None)
@given(seeds)
def test_creator_simulation_keeps_the_reports_statements(seed):
    tables = simulate.simulate_creator(seed)
    s = simulate.summarize_creator(tables)
    assert all(c.holds for c in simulate.check_claims(s, paper_data.CREATOR_CLAIMS))
    assert sus_acceptability(s["sus_mean"]) != "acceptable"    # "still has some issues"
    assert sus_adjective(s["sus_mean"]) not in ("Good", "Excellent", "Best imaginable")
    assert tables["tlx"][list(TLX_DIMENSIONS)].isin(range(1, 6)).all().all()
    assert tables["sus"][list(SUS_COLUMNS)].isin(range(1, 6)).all().all()
    assert len(tables["sus"]) == paper_data.CREATOR_STUDY["n"]


def test_magictoon_answers_are_on_the_assumed_scale():
    lo, hi, step = paper_data.MAGICTOON_TLX_SCALE
    assert hi >= max(paper_data.MAGICTOON_TLX_PRINTED.values())
    t = simulate.simulate_magictoon(3)["tlx"]
    v = t[list(TLX_DIMENSIONS)].to_numpy()
    assert ((v >= lo) & (v <= hi)).all() and np.allclose(np.round(v / step) * step, v)
    assert t.attrs["simulated"] and t.attrs["scale"] == "0-10"


def test_whole_number_answers_cannot_give_three_printed_means():
    # the reason MAGICTOON_TLX_SCALE is finer than whole points
    n = paper_data.MAGICTOON_STUDY["n"]
    rng = np.random.default_rng(0)
    impossible = []
    for key, m in paper_data.MAGICTOON_TLX_PRINTED.items():
        try:
            simulate.exact_mean_ratings(rng, m, n, 0, 10, 1, 0.5)
        except StudyDataError:
            impossible.append(m)
    assert sorted(impossible) == [1.25, 1.39, 1.46]


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 60), st.integers(0, 400), st.sampled_from([(1, 5, 1), (0, 10, 0.1), (0, 100, 5)]), seeds)
def test_exact_mean_ratings_hits_any_reachable_mean(n, k, scale, seed):
    lo, hi, step = scale
    levels = round((hi - lo) / step)
    total = k % (levels * n + 1)
    target = lo + total * step / n
    x = simulate.exact_mean_ratings(np.random.default_rng(seed), target, n, lo, hi, step, sd=2 * step,
                                    decimals=9)
    assert len(x) == n and x.min() >= lo and x.max() <= hi
    assert np.allclose(np.round((x - lo) / step) * step + lo, x)
    assert x.mean() == pytest.approx(target, abs=1e-9)


def test_other_group_sizes_are_refused():
    with pytest.raises(StudyDataError):
        simulate.simulate_magictoon(n_female=20, n_male=18)


def test_first_rank_counts_cover_every_system():
    counts = paper_data.magictoon_first_rank_counts()
    for q in ("Q4", "Q5"):
        for g in ("female", "male"):
            assert sum(counts[(q, g, s)] for s in MAGICTOON_SYSTEMS) == paper_data.MAGICTOON_STUDY[g]
