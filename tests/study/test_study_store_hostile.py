"""The response store refuses at add() what would break every later table."""
import numpy as np
import pytest

from creator_nb.errors import StudyDataError
from creator_nb.study import Response, ResponseStore


def sus(**kw):
    return {f"sus{i}": 3 for i in range(1, 11)} | kw


def test_a_file_that_is_not_sqlite_is_a_clear_error(tmp_path):
    p = tmp_path / "notes.db"
    p.write_bytes(b"these are my notes, not a database\n" * 50)
    before = p.read_bytes()
    with pytest.raises(StudyDataError, match="not a response store"):
        ResponseStore(p)
    assert p.read_bytes() == before  # left as it was
    with pytest.raises(StudyDataError, match="folder"):
        ResponseStore(tmp_path)


def test_numpy_numbers_are_stored_as_numbers(tmp_path):
    store = ResponseStore(tmp_path / "r.db")
    answers = {f"sus{i}": v for i, v in zip(range(1, 11), np.arange(1, 11) % 5 + 1)}
    answers["sus1"] = np.float32(4.0)
    assert store.add(Response("sus", "P1", answers, meta={"age": np.int64(31), "ok": np.bool_(True)}))
    df = store.to_frame("sus")
    assert df.loc[0, "sus1"] == 4.0 and df.loc[0, "sus2"] == 3 and df.loc[0, "age"] == 31
    with pytest.raises(StudyDataError, match="finite"):
        store.add(Response("sus", "P2", sus(sus3=np.nan)))


@pytest.mark.parametrize("answers", [[3] * 10, "3333333333", None, (("sus1", 3),), {1: 3}, {"sus11": 3},
                                     {"sus1": [3]}, {"sus1": "three"}])
def test_answers_that_are_not_item_dicts_are_refused(tmp_path, answers):
    store = ResponseStore(tmp_path / "r.db")
    store.add(Response("sus", "P0", sus()))
    with pytest.raises(StudyDataError):
        store.add(Response("sus", "P1", answers))
    assert len(store) == 1
    assert store.to_frame("sus")["participant"].tolist() == ["P0"]  # later tables still work


@pytest.mark.parametrize("key", ["sus1", "participant", "task", "response_id", "mental", "submitted_at"])
def test_meta_cannot_hide_a_real_column(tmp_path, key):
    store = ResponseStore(tmp_path / "r.db")
    with pytest.raises(StudyDataError, match="hide"):
        store.add(Response("sus", "P1", sus(), meta={key: 1}))
    assert len(store) == 0


def test_participant_none_is_refused_never_the_text_none(tmp_path):
    store = ResponseStore(tmp_path / "r.db")
    for bad in (None, float("nan"), "  ", ["P"], True):
        with pytest.raises(StudyDataError):
            store.add(Response("sus", bad, sus()))
    store.add(Response("sus", 17, sus(), task=None))
    df = store.to_frame("sus")
    assert df["participant"].tolist() == ["17"] and "None" not in df.to_string()


def test_preference_answers_are_checked(tmp_path):
    store = ResponseStore(tmp_path / "r.db")
    assert store.add(Response("preference", "P1", {"Q1": "MagicToon", "Q4": {"A": np.int64(1), "B": 2}}))
    with pytest.raises(StudyDataError):
        store.add(Response("preference", "P2", {"Q4": {"A": 1.5}}))
    assert store.to_frame("ranking")["rank"].tolist() == [1, 2]


def test_rows_changed_by_another_program_are_a_clear_error(tmp_path):
    import sqlite3
    store = ResponseStore(tmp_path / "r.db")
    store.add(Response("sus", "P1", sus()))
    with sqlite3.connect(tmp_path / "r.db") as con:
        con.execute("UPDATE responses SET answers = '[3, 3'")
    with pytest.raises(StudyDataError, match="not readable"):
        store.to_frame("sus")
    with sqlite3.connect(tmp_path / "r.db") as con:
        con.execute("UPDATE responses SET answers = '[3, 3]'")  # a list, stored by an older version
    with pytest.raises(StudyDataError, match="not a dict"):
        store.to_frame("sus")
