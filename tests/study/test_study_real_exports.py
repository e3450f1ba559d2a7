"""Real questionnaire exports: messy headers, labels, codes, separators, extra header rows.

Every fixture is a 30-participant export generated with a fixed seed; the
expected scores come from the same answers written canonically.
"""
import numpy as np
import pandas as pd
import pytest

from creator_nb.errors import StudyDataError
from creator_nb.study import from_frame, read_csv, sus_scores, tlx_scores
from creator_nb.study.instruments import SUS_COLUMNS, SUS_ITEMS, TLX_DIMENSIONS

N = 30
LABELS = ["Strongly disagree", "Disagree", "Neither agree nor disagree", "Agree", "Strongly agree"]
CAMEL = {"mental": "MentalDemand", "physical": "PhysicalDemand", "temporal": "TemporalDemand",
         "effort": "Effort", "frustration": "Frustration", "performance": "Performance"}


def codes_ids(seed):
    rng = np.random.default_rng(seed)
    ids = [f"{rng.integers(100, 999)}{chr(65 + rng.integers(26))}{chr(65 + rng.integers(26))}" for _ in range(N)]
    ids = [f"{p}{i}" for i, p in enumerate(ids)]  # unique
    return rng, ids


def sus_answers(seed=1):
    rng, ids = codes_ids(seed)
    return ids, rng.integers(1, 6, size=(N, 10))


def canonical_sus(ids, A):
    return pd.DataFrame({"participant": ids, **{c: A[:, k] for k, c in enumerate(SUS_COLUMNS)}})


def tlx_answers(seed=2):
    rng, ids = codes_ids(seed)
    return ids, 5 * rng.integers(0, 21, size=(N, 6))


def write(tmp_path, text, name="export.csv", encoding="utf-8"):
    p = tmp_path / name
    p.write_bytes(text.encode(encoding))
    return p


def sus_export(ids, A, sep=",", timestamp=False):
    head = (["Timestamp"] if timestamp else []) + ["Participant ID"] + [f'" {t}"' for t in SUS_ITEMS]
    rows = []
    for k, pid in enumerate(ids):
        stamp = [f"2024/03/{1 + k % 28:02d} 10:{k:02d}:00 AM GMT+1"] if timestamp else []
        rows.append(sep.join(stamp + [pid] + [LABELS[a - 1] for a in A[k]]))
    return sep.join(head) + "\n" + "\n".join(rows) + "\n"


def test_sus_with_item_texts_labels_and_codes_reads_without_options(tmp_path):
    ids, A = sus_answers()
    df = read_csv(write(tmp_path, sus_export(ids, A, timestamp=True)), instrument="sus")
    assert df["participant"].tolist() == ids  # codes such as 874GE stay text
    assert (df[list(SUS_COLUMNS)].to_numpy() == A).all()
    want = sus_scores(canonical_sus(ids, A))["sus"].to_numpy()
    assert np.allclose(sus_scores(df)["sus"].to_numpy(), want)
    assert "Timestamp" in df.columns  # Google Forms' timestamp is carried along


def test_sus_semicolons_bom_and_windows_encoding(tmp_path):
    ids, A = sus_answers(3)
    text = sus_export(ids, A, sep=";").replace("Participant ID", "Participant ID (Teilnehmer-Nr.)")
    text = text.replace("Teilnehmer-Nr.", "Teilnehmer-Nr. \u00fc")  # a non-ASCII header byte in cp1252
    for enc, name in (("utf-8-sig", "bom.csv"), ("cp1252", "win.csv")):
        p = write(tmp_path, text, name, enc)
        df = read_csv(p, instrument="sus")
        assert df["participant"].tolist() == ids
        assert (df[list(SUS_COLUMNS)].to_numpy() == A).all()


def test_blank_rows_are_skipped_and_lines_still_right(tmp_path):
    ids, A = sus_answers(4)
    lines = sus_export(ids, A).splitlines()
    lines.insert(3, "")                       # a blank line after the 2nd participant
    lines.insert(6, "," * 10)                 # a row of empty cells
    bad = lines[8].split(",")
    bad[3] = "Strongly agre"                  # typo on file line 9, the 3rd item
    lines[8] = ",".join(bad)
    with pytest.raises(StudyDataError) as err:
        read_csv(write(tmp_path, "\n".join(lines) + "\n"), instrument="sus")
    assert "line 9" in str(err.value) and "'sus3'" in str(err.value)
    lines[8] = ",".join(bad[:3] + ["Agree"] + bad[4:])
    df = read_csv(write(tmp_path, "\n".join(lines) + "\n"), instrument="sus")
    assert len(df) == N


def test_digit_and_label_that_disagree_name_line_and_column(tmp_path):
    ids, A = sus_answers(5)
    cells = lambda a: f"{a} - {LABELS[a - 1]}"  # noqa: E731
    rows = [",".join([pid] + [cells(a) for a in A[k]]) for k, pid in enumerate(ids)]
    header = "Participant ID," + ",".join(f"Q{i}" for i in range(1, 11))
    df = read_csv(write(tmp_path, header + "\n" + "\n".join(rows) + "\n"), instrument="sus")
    assert (df[list(SUS_COLUMNS)].to_numpy() == A).all()  # agreeing digit+label cells read
    parts = rows[6].split(",")
    parts[2] = "5 - Strongly disagree"  # line 8, Q2
    rows[6] = ",".join(parts)
    with pytest.raises(StudyDataError) as err:
        read_csv(write(tmp_path, header + "\n" + "\n".join(rows) + "\n"), instrument="sus")
    msg = str(err.value)
    assert "line 8, column 'sus2'" in msg and "disagree" in msg


def test_tlx_camelcase_headers_0_100(tmp_path):
    ids, R = tlx_answers()
    header = "Participant ID," + ",".join(CAMEL[d] for d in ("mental", "physical", "temporal", "effort",
                                                             "frustration", "performance"))
    order = [TLX_DIMENSIONS.index(d) for d in ("mental", "physical", "temporal", "effort", "frustration",
                                                "performance")]
    rows = [",".join([pid] + [str(v) for v in R[k, order]]) for k, pid in enumerate(ids)]
    df = read_csv(write(tmp_path, header + "\n" + "\n".join(rows) + "\n"), instrument="tlx")
    assert df.attrs["scale"] == "0-100"
    assert (df[list(TLX_DIMENSIONS)].to_numpy() == R).all()
    assert np.allclose(tlx_scores(df)["raw_tlx"], R.mean(axis=1))


def test_tlx_decimal_commas_with_semicolons(tmp_path):
    ids, R = tlx_answers(6)
    Rf = R + 0.5 * (R < 100)
    header = "participant;" + ";".join(CAMEL[d] for d in TLX_DIMENSIONS)
    rows = [";".join([pid] + [f"{v:.1f}".replace(".", ",") for v in Rf[k]]) for k, pid in enumerate(ids)]
    df = read_csv(write(tmp_path, header + "\n" + "\n".join(rows) + "\n"), instrument="tlx")
    assert np.allclose(df[list(TLX_DIMENSIONS)].to_numpy(), Rf)


def one_to_five_coded_from_zero(seed=7):
    rng, ids = codes_ids(seed)
    return ids, rng.integers(0, 5, size=(N, 6))  # a 1-5 form exported as 0-4


def test_tlx_zero_based_codes_are_refused_not_scored_as_0_100():
    ids, C = one_to_five_coded_from_zero()
    df = pd.DataFrame({"participant": ids, **{d: C[:, k] for k, d in enumerate(TLX_DIMENSIONS)}})
    with pytest.raises(StudyDataError) as err:
        from_frame(df, "tlx")
    assert 'scale="0-4"' in str(err.value)
    tidy = from_frame(df, "tlx", scale="0-4")
    assert tidy.attrs["scale"] == "1-5" and tidy.attrs["codes"] == "0-4"
    assert (tidy[list(TLX_DIMENSIONS)].to_numpy() == C + 1).all()
    as_marks = from_frame(df, "tlx", scale="0-100")  # the user says they are marks: they are
    assert (as_marks[list(TLX_DIMENSIONS)].to_numpy() == C).all()


def test_tlx_scale_named_in_the_headers():
    ids, C = one_to_five_coded_from_zero(8)
    df = pd.DataFrame({"participant": ids, **{f"{CAMEL[d]} (0-4)": C[:, k] for k, d in enumerate(TLX_DIMENSIONS)}})
    tidy = from_frame(df, "tlx")
    assert (tidy[list(TLX_DIMENSIONS)].to_numpy() == C + 1).all()


def test_sus_zero_based_codes():
    ids, A = sus_answers(9)
    df = canonical_sus(ids, A - 1)
    if (A - 1).min() == 0 and (A - 1).max() <= 4:
        with pytest.raises(StudyDataError, match='scale="0-4"'):
            from_frame(df, "sus")
    tidy = from_frame(df, "sus", scale="0-4")
    assert np.allclose(sus_scores(tidy)["sus"], sus_scores(canonical_sus(ids, A))["sus"])
    with pytest.raises(StudyDataError, match="Unknown SUS scale"):
        from_frame(df, "sus", scale="0-100")


def test_qualtrics_export_with_two_extra_header_rows(tmp_path):
    ids, A = sus_answers(10)
    short = ["StartDate", "EndDate", "ResponseId", "PID"] + [f"Q5_{i}" for i in range(1, 11)]
    texts = ["Start Date", "End Date", "Response ID", "Participant code"] + [
        f'"Please rate the system. - {t}"' for t in SUS_ITEMS]
    imports = ['"{""ImportId"":""startDate""}"', '"{""ImportId"":""endDate""}"', '"{""ImportId"":""_recordId""}"',
               '"{""ImportId"":""QID1_TEXT""}"'] + [f'"{{""ImportId"":""QID5_{i}""}}"' for i in range(1, 11)]
    rows = [",".join(["2024-01-01 10:00:00", "2024-01-01 10:05:00", f"R_{k:04d}", pid]
                     + [str(a) for a in A[k]]) for k, pid in enumerate(ids)]
    text = "\n".join([",".join(short), ",".join(texts), ",".join(imports)] + rows) + "\n"
    df = read_csv(write(tmp_path, text), instrument="sus", participant="PID")
    assert df["participant"].tolist() == ids
    assert (df[list(SUS_COLUMNS)].to_numpy() == A).all()
    # without a participant column of its own, Qualtrics' ResponseId is used
    df2 = read_csv(write(tmp_path, text.replace("PID", "Colour"), "q2.csv"), instrument="sus")
    assert df2["participant"].tolist() == [f"R_{k:04d}" for k in range(N)]


def test_excel_unicode_text_export_utf16_tabs(tmp_path):
    ids, A = sus_answers(11)
    text = sus_export(ids, A, sep="\t")
    df = read_csv(write(tmp_path, text, "unicode.txt", "utf-16"), instrument="sus")
    assert (df[list(SUS_COLUMNS)].to_numpy() == A).all()


def test_an_excel_workbook_is_named_as_such(tmp_path):
    p = tmp_path / "export.csv"
    p.write_bytes(b"PK\x03\x04" + b"\x00" * 100)
    with pytest.raises(StudyDataError, match="Excel workbook"):
        read_csv(p, instrument="sus")
    with pytest.raises(StudyDataError, match="No such file"):
        read_csv(tmp_path / "missing.csv", instrument="sus")
