"""The response store (double submit, restart) and the forms driven by fake events."""
import sqlite3

import pytest

from creator_nb.errors import StudyDataError
from creator_nb.study import Response, ResponseStore, pseudonymize, sus_scores, tlx_scores
from creator_nb.study.widgets import PreferenceForm, SUSForm, TLXForm, TLXPairsForm


@pytest.fixture
def db(tmp_path):
    return tmp_path / "study" / "responses.db"


def test_double_add_inserts_once_and_survives_restart(db):
    store = ResponseStore(db)
    r = Response("sus", "P-1", {f"sus{i}": 3 for i in range(1, 11)})
    assert store.add(r) is True
    assert store.add(r) is False
    reopened = ResponseStore(db)  # a kernel restart: a new object on the same file
    assert len(reopened) == 1
    got = reopened.responses("sus")[0]
    assert got == r
    with sqlite3.connect(db) as con:  # the constraint is in the schema, not only in Python
        with pytest.raises(sqlite3.IntegrityError):
            con.execute("INSERT INTO responses VALUES (?, 'sus', 'x', '', 't', '{}', '{}')", (r.response_id,))


def test_store_rejects_bad_response(db):
    store = ResponseStore(db)
    with pytest.raises(StudyDataError):
        store.add(Response("nasa", "P", {}))
    with pytest.raises(StudyDataError):
        store.add(Response("sus", "  ", {}))


def test_pseudonymize_is_stable_and_salted():
    a = pseudonymize("Ada Lovelace", "s1")
    assert a == pseudonymize("  ada   lovelace ", "s1") and a != pseudonymize("Ada Lovelace", "s2")
    assert a.startswith("P-") and "ada" not in a.lower()[2:]


def test_sus_form_double_click_and_score(db):
    store = ResponseStore(db)
    form = SUSForm(store, participant="P-01")
    answers = [4, 2, 5, 1, 3, 2, 4, 2, 5, 3]
    for box, v in zip(form.items.values(), answers):
        box.value = v
    form.submit.click()
    form.submit.click()  # double click: same response id
    assert "Already saved" in form.status.value
    df = ResponseStore(db).to_frame("sus")
    assert len(df) == 1
    assert sus_scores(df)["sus"].iloc[0] == pytest.approx(77.5)  # as computed by hand in test_sus_by_hand


def test_sus_form_missing_answers_store_nothing(db):
    store = ResponseStore(db)
    form = SUSForm(store, participant="")
    form.items["sus1"].value = 3
    form.submit.click()
    assert len(store) == 0
    assert "participant id" in form.status.value and "Q10" in form.status.value and "Q1," not in form.status.value


def test_tlx_form_0_100_untouched_slider_and_next(db):
    store = ResponseStore(db)
    form = TLXForm(store, scale="0-100", participant="P-02", tasks=["T1", "T2", "T3"])
    values = dict(mental=55, physical=10, temporal=30, performance=20, effort=45)
    for d, v in values.items():
        form.items[d].value = v
    form.submit.click()
    assert len(store) == 0 and "Frustration" in form.status.value
    form.items["frustration"].value = 5
    form.submit.click()
    first_id = form.response_id
    form.reset()
    assert form.response_id != first_id and form.items["mental"].value == 50
    form.participant.value = "P-02"
    form.task.value = "T2"
    for d in form.items:
        form.items[d].value = 60
    form.submit.click()
    df = store.to_frame("tlx")
    assert df["task"].tolist() == ["T1", "T2"] and df.attrs["scale"] == "0-100"
    out = tlx_scores(df)
    assert out["raw_tlx"].tolist() == pytest.approx([(55 + 10 + 30 + 20 + 45 + 5) / 6, 60.0])


def test_tlx_form_0_10_line_keeps_tenths_and_reverses_on_its_own_scale(db):
    store = ResponseStore(db)
    form = TLXForm(store, scale="0-10", participant="P-04", task="magO")
    values = dict(mental=1.3, physical=2.7, temporal=0.4, performance=8.6, effort=1.9, frustration=1.1)
    for d, v in values.items():
        form.items[d].value = v
    form.submit.click()
    df = store.to_frame("tlx")
    assert df.attrs["scale"] == "0-10"
    assert [df[d].iloc[0] for d in values] == pytest.approx(list(values.values()))
    out = tlx_scores(df, reverse_performance=True)
    expected = (sum(values.values()) - values["performance"] + (10 - values["performance"])) / 6
    assert out["raw_tlx"].iloc[0] == pytest.approx(expected)
    form.reset()
    assert form.items["mental"].value == pytest.approx(5.0)


def test_tlx_1_to_5_and_pairs_give_weighted_score(db):
    store = ResponseStore(db)
    form = TLXForm(store, scale="1-5", participant="P-03", task="T1")
    for d, v in zip(form.items, [5, 1, 1, 1, 1, 1]):
        form.items[d].value = v
    form.submit.click()
    pairs = TLXPairsForm(store, participant="P-03", task="T1")
    for key, box in pairs.items.items():
        box.value = "mental" if "mental" in key else key.split("_vs_")[0]
    pairs.submit.click()
    ratings, weights = store.to_frame("tlx"), store.to_frame("tlx_pairs")
    from creator_nb.study import tlx_weights
    w = tlx_weights(weights)
    assert w.loc[0, "mental"] == 5 and w.loc[0, "frustration"] == 0
    # weights mental 5, physical 4, temporal 3, performance 2, effort 1, frustration 0
    expected = (5 * 5 + 4 + 3 + 2 + 1 + 0) / 15
    assert tlx_scores(ratings, weighted=True, weights=w)["weighted_tlx"].iloc[0] == pytest.approx(expected)


def test_preference_form_rankings(db):
    store = ResponseStore(db)
    form = PreferenceForm(store, participant="P-04", meta={"gender": "female"})
    form.items["Q1"].value = "MagicToon"
    form.items["Q2"].value = "RigMesh"
    form.items["Q3"].value = "Chromville"
    for q in ("Q4", "Q5"):
        for d in form.items[q].values():
            d.value = 1  # all ranks 1: invalid
    form.submit.click()
    assert len(store) == 0 and "Q4" in form.status.value
    for q in ("Q4", "Q5"):
        for r, d in zip((2, 1, 3), form.items[q].values()):
            d.value = r
    form.submit.click()
    votes, ranks = store.to_frame("choice"), store.to_frame("ranking")
    assert votes.set_index("question")["choice"].to_dict() == {"Q1": "MagicToon", "Q2": "RigMesh",
                                                               "Q3": "Chromville"}
    q4 = ranks[ranks["question"] == "Q4"].set_index("option")["rank"].to_dict()
    assert q4 == {"MagicToon": 2, "RigMesh": 1, "Chromville": 3}
    assert set(ranks["gender"]) == {"female"}
