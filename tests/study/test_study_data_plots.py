"""Paper numbers, simulated data and the plots drawn from them."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from creator_nb.study import (  # noqa: E402
    describe,
    describe_items,
    first_rank_shares,
    ranking_scores,
    vote_shares,
)
from creator_nb.study import paper_data, plots, simulate  # noqa: E402
from creator_nb.study.scoring import ranking_score_bounds  # noqa: E402
from creator_nb.study.instruments import SUS_COLUMNS, TLX_DIMENSIONS  # noqa: E402


def test_magictoon_numbers_are_consistent():
    fr = paper_data.magictoon_first_rank_percent()
    # every printed percentage is a whole number of children of the group
    for row in fr.itertuples():
        assert abs(row.percent / 100 * row.n - row.count) < 0.05
    assert (fr.groupby(["question", "gender"])["count"].sum() == fr.groupby(["question", "gender"])["n"].first()).all()
    q4m = fr.set_index(["question", "gender", "answer"]).loc[("Q4", "male", "MagicToon")]
    assert q4m["derived"] and q4m["count"] == 18 - 3 - 3
    tlx = paper_data.magictoon_tlx_means()
    assert tlx["mean"].notna().sum() == 12 and len(tlx) == 24


def test_simulation_is_seeded_and_labelled():
    a, b = simulate.simulate_creator(seed=5), simulate.simulate_creator(seed=5)
    assert a["tlx"].equals(b["tlx"]) and a["sus"].equals(b["sus"])
    assert not a["sus"].equals(simulate.simulate_creator(seed=6)["sus"])
    assert a["tlx"].attrs["simulated"] and a["tlx"]["participant"].str.startswith("SIM-").all()
    m = simulate.simulate_magictoon(seed=1)
    assert (m["participants"]["gender"] == "female").sum() == 25
    assert ranking_scores(m["rankings"])["score"].between(1, 3).all()  # valid permutations
    lo, hi, step = paper_data.MAGICTOON_TLX_SCALE
    vals = m["tlx"][list(TLX_DIMENSIONS)].to_numpy()
    assert ((vals >= lo) & (vals <= hi)).all() and np.allclose(np.round(vals / step) * step, vals)


def bar_heights(ax):
    return [p.get_height() for p in ax.patches]


def test_tlx_plot_heights_and_not_printed_marker():
    ax = plots.plot_tlx_means(paper_data.magictoon_tlx_means(), title="t")
    heights = bar_heights(ax)
    assert len(heights) == 24 and sorted(h for h in heights if h > 0)[-1] == pytest.approx(7.70)
    assert sum(t.get_text() == "n/p" for t in ax.texts) == 12
    plt.close("all")


def test_sus_and_share_plots():
    sim = simulate.simulate_creator()
    summary = describe_items(sim["sus"], SUS_COLUMNS)
    ax = plots.plot_sus_items(summary)
    widths = [p.get_width() for p in ax.patches]
    assert widths == pytest.approx(summary["mean"].tolist())
    m = simulate.simulate_magictoon()
    ax = plots.plot_votes(vote_shares(m["votes"], by="gender"), group="gender")
    # stacked bars of each question and group add up to 100 %
    stacks = {}
    for p in ax.patches:
        stacks[round(p.get_x(), 3)] = stacks.get(round(p.get_x(), 3), 0) + p.get_height()
    assert np.allclose(list(stacks.values()), 100)
    shares = first_rank_shares(m["rankings"], by="gender")
    ax = plots.plot_first_rank_shares(shares, group="gender")
    assert sorted(bar_heights(ax)) == pytest.approx(sorted(shares["share"] * 100))
    rs = describe(ranking_scores(m["rankings"]), "score", by=["question", "option"])
    ax = plots.plot_ranking_scores(rs)
    assert sorted(bar_heights(ax)) == pytest.approx(sorted(rs["mean"]))
    plt.close("all")


def _diamonds(ax):
    return [ln for ln in ax.lines if ln.get_marker() == "D"]


def test_printed_values_are_diamonds_and_the_rest_is_hatched():
    sim = simulate.simulate_magictoon(seed=4)
    paper = paper_data.magictoon_tlx_means()
    summary = describe_items(sim["tlx"], TLX_DIMENSIONS, by="task", name="dimension")
    ax = plots.plot_tlx_means(summary, printed=paper)
    n_printed = int(paper["mean"].notna().sum())
    assert len(_diamonds(ax)) == n_printed
    assert sum(bool(p.get_hatch()) for p in ax.patches) == len(paper) - n_printed
    # each diamond sits on its bar: the simulation reproduces the printed means
    tops = sorted(round(p.get_height(), 2) for p in ax.patches if not p.get_hatch())
    assert tops == pytest.approx(sorted(paper["mean"].dropna()), abs=0.005)
    assert sorted(d.get_ydata()[0] for d in _diamonds(ax)) == pytest.approx(sorted(paper["mean"].dropna()))
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert plots.PRINTED_LABEL in legend and plots.SIMULATED_ONLY_LABEL in legend
    fr = paper_data.magictoon_first_rank_percent()
    printed = fr.assign(share=np.where(fr["derived"], np.nan, fr["percent"] / 100))
    ax = plots.plot_first_rank_shares(first_rank_shares(sim["rankings"], by="gender"), group="gender",
                                      printed=printed)
    assert len(_diamonds(ax)) == int((~fr["derived"]).sum())
    assert sum(bool(p.get_hatch()) for p in ax.patches) == int(fr["derived"].sum())
    plt.close("all")


def test_ranking_bounds_are_drawn_on_their_bars():
    sim = simulate.simulate_magictoon(seed=4)
    rs = describe(ranking_scores(sim["rankings"]), "score", by=["question", "gender", "option"])
    fr = paper_data.magictoon_first_rank_percent()
    lo, hi = ranking_score_bounds((fr["count"] / fr["n"]).to_numpy())
    bounds = fr.assign(option=fr["answer"], low=lo, high=hi)
    ax = plots.plot_ranking_scores(rs, group="gender", bounds=bounds)
    brackets = [ln for ln in ax.lines if ln.get_marker() == "_" and ln.get_linestyle() == "-"]
    assert len(brackets) == len(fr)
    assert sorted(tuple(np.round(b.get_ydata(), 6)) for b in brackets) == \
        sorted(zip(np.round(lo, 6), np.round(hi, 6)))
    plt.close("all")
