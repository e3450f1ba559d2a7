"""Read questionnaire exports into one tidy, validated table.

Real exports come in many shapes: numeric Likert codes or words ("Strongly
agree"), 0-100 TLX columns in any order named by their dimension, the item texts
as column headers, one row per participant (wide) or one row per answer (long).
:func:`from_frame` turns any of them into the canonical table the scoring
functions take; :func:`read_csv` does the same for a file.

Canonical tables
----------------
``instrument="sus"``
    columns ``participant`` (str), optional ``task``, ``sus1`` .. ``sus10``
    (integers 1-5), then any other columns of the input (``gender`` ...).
``instrument="tlx"``
    columns ``participant``, optional ``task``, the six dimensions
    :data:`~creator_nb.study.instruments.TLX_DIMENSIONS` (numbers on the form's
    scale), the 15 pairwise columns ``mental_vs_physical`` ... when the export has
    them (the chosen dimension's name), then any other columns.

``DataFrame.attrs`` carries ``instrument`` and, for TLX, ``scale`` ("0-100" or "1-5").
Every problem is a :class:`~creator_nb.errors.StudyDataError` that names the rows
and columns at fault.
"""
from __future__ import annotations

import difflib
import io
import os
import re

import numpy as np
import pandas as pd

from creator_nb.errors import StudyDataError
from creator_nb.study.instruments import (
    LIKERT_AGREE_5,
    SUS_COLUMNS,
    SUS_ITEMS,
    TLX_DESCRIPTIONS,
    TLX_DIMENSIONS,
    TLX_PAIRS,
    TLX_SCALES,
    TLX_TEXT_LABELS,
    pair_column,
)

__all__ = ["read_csv", "from_frame", "item_columns", "normalize_label"]

_PARTICIPANT_ALIASES = {
    "participant", "participantid", "participantcode", "pid", "id", "subject", "subjectid",
    "respondent", "respondentid", "user", "userid", "pseudonym", "code",
}
_TASK_ALIASES = {"task", "taskid", "condition", "system", "trial", "session"}
_ITEM_ALIASES = {"item", "question", "dimension", "scale", "subscale", "measure", "variable"}
_VALUE_ALIASES = {"value", "response", "rating", "score", "answer"}

# Words of a TLX header or description that name one dimension.
_TLX_KEYWORDS = {
    "mental": "mental", "mentally": "mental", "md": "mental",
    "physical": "physical", "physically": "physical", "pd": "physical",
    "temporal": "temporal", "hurried": "temporal", "rushed": "temporal", "td": "temporal",
    "time": "temporal",
    "performance": "performance", "successful": "performance", "perf": "performance",
    "op": "performance",
    "effort": "effort", "ef": "effort",
    "frustration": "frustration", "frustrated": "frustration", "fr": "frustration",
}
_MAX_LISTED = 12
_CAMEL = re.compile(r"(?<=[a-z])(?=[A-Z])")
_RANGE = re.compile(r"(\d+)\s*(?:-|\u2013|\u2014|to)\s*(\d+)")
_DECIMAL_COMMA = re.compile(r"[+-]?\d+,\d+")
#: Participant columns used only when no better one exists (Qualtrics' own response id).
_PARTICIPANT_FALLBACK = {"responseid", "responseidentifier"}
#: Export codings of the forms' scales: code scale -> (form scale, offset added to the codes).
_CODINGS = {"0-4": ("1-5", 1)}
_SYSTEM_SYNONYMS = re.compile(r"\b(tool|app|application|website|product|software|interface)\b")


def normalize_label(text) -> str:
    """Lower-case a header or answer label and keep only words and digits.

    Parameters
    ----------
    text : object
        A column header or a cell value.

    Returns
    -------
    str
        ``"  Strongly  Agree!"`` -> ``"strongly agree"``; CamelCase is split
        (``"MentalDemand"`` -> ``"mental demand"``).
    """
    text = _CAMEL.sub(" ", str(text))  # "MentalDemand" -> "Mental Demand"
    return " ".join(re.sub(r"[^0-9a-z]+", " ", text.lower()).split())


def item_columns(instrument: str) -> tuple[str, ...]:
    """The canonical answer columns of an instrument.

    Parameters
    ----------
    instrument : {"sus", "tlx"}

    Returns
    -------
    tuple of str
    """
    return SUS_COLUMNS if _check_instrument(instrument) == "sus" else TLX_DIMENSIONS


def _check_instrument(instrument: str) -> str:
    name = str(instrument).lower()
    if name not in ("sus", "tlx"):
        raise StudyDataError(f"Unknown instrument {instrument!r}.", hint='Use "sus" or "tlx".')
    return name


def _match_sus(header: str) -> str | None:
    norm = normalize_label(header)
    m = re.fullmatch(r"(?:sus|q|item|question)?\s*0*(\d{1,2})(?:\s+(.*))?", norm)
    if m and 1 <= int(m.group(1)) <= 10:
        return f"sus{int(m.group(1))}"
    text = _SYSTEM_SYNONYMS.sub("system", norm)
    scores = [difflib.SequenceMatcher(None, text, _SYSTEM_SYNONYMS.sub("system", normalize_label(t))).ratio()
              for t in SUS_ITEMS]
    best = int(np.argmax(scores))
    return SUS_COLUMNS[best] if scores[best] >= 0.85 else None


def _match_tlx(header: str) -> str | None:
    norm = normalize_label(header)
    for dim, text in TLX_DESCRIPTIONS.items():
        if difflib.SequenceMatcher(None, norm, normalize_label(text)).ratio() >= 0.85:
            return dim
    found = {_TLX_KEYWORDS[w] for w in norm.split() if w in _TLX_KEYWORDS}
    return found.pop() if len(found) == 1 else None


def _match_pair(header: str) -> str | None:
    parts = re.split(r"\s+(?:vs|versus|or)\s+", normalize_label(header).replace("_", " "))
    if len(parts) != 2:
        return None
    a, b = _match_tlx(parts[0]), _match_tlx(parts[1])
    for pa, pb in TLX_PAIRS:
        if {a, b} == {pa, pb}:
            return pair_column(pa, pb)
    return None


def _find_column(df: pd.DataFrame, explicit, aliases: set[str], what: str, required: bool):
    if explicit is not None:
        if explicit not in df.columns:
            raise StudyDataError(f"There is no {what} column {explicit!r}.",
                                 hint=f"Columns are: {', '.join(map(str, df.columns))}.")
        return explicit
    hits = [c for c in df.columns if normalize_label(c).replace(" ", "") in aliases]
    if not hits:  # "Participant ID (as given by the experimenter)"
        hits = [c for c in df.columns
                if any("".join(normalize_label(c).split()[:k]) in aliases for k in (1, 2))
                and len(normalize_label(c).split()) <= 8]
    if len(hits) > 1:
        raise StudyDataError(f"Several columns could be the {what}: {', '.join(map(repr, hits))}.",
                             hint=f"Name the right one with {what}=...")
    if not hits and required:
        raise StudyDataError(f"No {what} column found.",
                             hint=f"Name it with {what}=...; columns are: "
                                  f"{', '.join(map(str, df.columns))}.")
    return hits[0] if hits else None


def _where(index, line_offset) -> str:
    if isinstance(index, str):
        return index
    return f"row {index}" if line_offset is None else f"line {index + line_offset}"


def _raise_cells(problems, what: str, hint: str):
    listed = "; ".join(problems[:_MAX_LISTED])
    more = f" (and {len(problems) - _MAX_LISTED} more)" if len(problems) > _MAX_LISTED else ""
    raise StudyDataError(f"{len(problems)} invalid {what}: {listed}{more}.", hint=hint)


def _code(value, mapping: dict[str, float], shift: float = 0.0, check_labels: bool = True):
    """A cell -> (number or None, reason or None).

    Plain numbers get ``shift`` added (0-based export codes); a label is looked
    up in ``mapping``; a cell with both ("5 - Strongly agree") must agree.
    """
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return float(value) + shift, None
    text = str(value).strip()
    try:
        return float(text) + shift, None
    except ValueError:
        pass
    if _DECIMAL_COMMA.fullmatch(text):  # "57,5" from a decimal-comma locale
        return float(text.replace(",", ".")) + shift, None
    norm = normalize_label(text)
    if norm in mapping:
        return float(mapping[norm]), None
    digits = re.findall(r"\d+", norm)  # "5 - Strongly agree", "Strongly agree (5)"
    words = normalize_label(re.sub(r"\d+", " ", norm))
    if len(digits) == 1 and not words:
        return float(digits[0]) + shift, None
    if len(digits) == 1 and words in mapping:
        number = float(digits[0]) + shift
        if check_labels and number != float(mapping[words]):
            return None, (f"the number {digits[0]} and the label {words!r} ({float(mapping[words]):g}) disagree")
        return number, None
    return None, None


def _convert(df, columns, mapping, line_offset, lo, hi, integer, shift=0.0, check_labels=True):
    """Map every answer cell to a number in [lo, hi]; gather all bad cells."""
    problems, out = [], {}
    for col in columns:
        values = []
        for idx, cell in df[col].items():
            if cell is None or (isinstance(cell, float) and np.isnan(cell)) or \
                    (isinstance(cell, str) and not cell.strip()) or cell is pd.NA:
                problems.append(f"{_where(idx, line_offset)}, column {col!r}: missing")
                values.append(np.nan)
                continue
            code, reason = _code(cell, mapping, shift, check_labels)
            if code is None or not (lo <= code <= hi) or (integer and code != int(code)):
                problems.append(f"{_where(idx, line_offset)}, column {col!r}: {cell!r}"
                                + (f" ({reason})" if reason else ""))
            values.append(np.nan if code is None else code)
        out[col] = values
    return out, problems


def _resolve_mapping(instrument, mapping):
    base = LIKERT_AGREE_5 if instrument == "sus" else TLX_TEXT_LABELS
    if mapping is None:
        return dict(base)
    return {normalize_label(k): float(v) for k, v in mapping.items()}


def _long_to_wide(df, pid, task, line_offset, matcher, item_col, value_col):
    rows, unknown = [], []
    for idx, label in df[item_col].items():
        name = matcher(label) or _match_pair(label)
        if name is None:
            unknown.append(f"{_where(idx, line_offset)}: {label!r}")
        rows.append(name)
    if unknown:
        _raise_cells(unknown, f"item names in column {item_col!r}",
                     "Use the canonical names (sus1..sus10, mental, physical, ...) or the item texts.")
    keys = [pid] + ([task] if task else [])
    long = df[keys].copy()
    long["_item"] = rows
    long["_value"] = df[value_col].to_numpy()
    dup = long.duplicated(keys + ["_item"], keep=False)
    if dup.any():
        where = [_where(i, line_offset) for i in long.index[dup]]
        raise StudyDataError(f"The same item is answered twice by one participant at {', '.join(where[:_MAX_LISTED])}.",
                             hint="Remove the duplicate rows.")
    wide = long.pivot(index=keys, columns="_item", values="_value").reset_index()
    wide.columns.name = None
    labels = "participant " + wide[pid].astype(str)
    if task:
        labels = labels + ", task " + wide[task].astype(str)
    wide.index = labels.to_list()
    return wide


def from_frame(df: pd.DataFrame, instrument: str, *, participant: str | None = None,
               task: str | None = None, columns: dict | None = None, mapping: dict | None = None,
               layout: str = "auto", scale: str | None = None,
               _line_offset: int | None = None) -> pd.DataFrame:
    """Validate and tidy questionnaire answers into the canonical table.

    Parameters
    ----------
    df : pandas.DataFrame
        The answers, wide (one row per participant and task, one column per item)
        or long (columns participant, [task], item, value).
    instrument : {"sus", "tlx"}
        Which questionnaire.
    participant, task : str, optional
        Names of the participant-id and task/condition columns; found by name
        (``participant``, ``pid``, ``subject`` ...; ``task``, ``condition`` ...) if omitted.
    columns : dict, optional
        Explicit ``{header: canonical name}`` for headers that are not recognised.
    mapping : dict, optional
        ``{label: code}`` for text answers; the default understands the 5-point
        agreement labels (SUS) and "very low" .. "very high" (TLX 1-5).
    layout : {"auto", "wide", "long"}
        Table layout; ``auto`` uses long only when no item columns are found and
        item/value columns exist.
    scale : {"0-100", "1-5"}, optional
        TLX scale; inferred when omitted (1-5 if every answer is in 1-5, else 0-100).

    Returns
    -------
    pandas.DataFrame
        The canonical table described in the module docstring.

    Raises
    ------
    StudyDataError
        Missing participant ids, unknown or missing items, unreadable or
        out-of-range answers, duplicate participant/task rows; the message names
        the rows (``line N`` for a CSV file) and columns.
    """
    instrument = _check_instrument(instrument)
    if not isinstance(df, pd.DataFrame):
        raise StudyDataError(f"Expected a pandas DataFrame, got {type(df).__name__}.")
    if layout not in ("auto", "wide", "long"):
        raise StudyDataError(f"Unknown layout {layout!r}.", hint='Use "auto", "wide" or "long".')
    allowed = ("1-5", "0-4") if instrument == "sus" else tuple(TLX_SCALES) + tuple(_CODINGS)
    if scale is not None and scale not in allowed:
        raise StudyDataError(f"Unknown {instrument.upper()} scale {scale!r}.",
                             hint=f"Use one of {', '.join(map(repr, allowed))}.")
    df = df.rename(columns=lambda c: str(c).strip())
    if df.columns.duplicated().any():
        dups = sorted(set(df.columns[df.columns.duplicated()]))
        raise StudyDataError(f"Duplicate column names: {', '.join(map(repr, dups))}.")
    if df.empty:
        raise StudyDataError("The table has no rows.")
    if participant is None and not any(normalize_label(c).replace(" ", "") in _PARTICIPANT_ALIASES
                                       for c in df.columns):
        fallback = [c for c in df.columns if normalize_label(c).replace(" ", "") in _PARTICIPANT_FALLBACK]
        participant = fallback[0] if len(fallback) == 1 else None
    pid = _find_column(df, participant, _PARTICIPANT_ALIASES, "participant", True)
    tsk = _find_column(df.drop(columns=[pid]), task, _TASK_ALIASES, "task", False)
    keys = [pid] + ([tsk] if tsk else [])
    missing_id = df[pid].isna() | (df[pid].astype(str).str.strip() == "")
    if missing_id.any():
        where = [_where(i, _line_offset) for i in df.index[missing_id]]
        raise StudyDataError(f"Missing participant id in column {pid!r} at {', '.join(where[:_MAX_LISTED])}.",
                             hint="Every answer needs a (pseudonymous) participant id.")

    matcher = _match_sus if instrument == "sus" else _match_tlx
    explicit = {str(k).strip(): v for k, v in (columns or {}).items()}
    wanted = item_columns(instrument)
    pairs = [pair_column(a, b) for a, b in TLX_PAIRS] if instrument == "tlx" else []
    renames, seen = {}, {}
    for col in df.columns:
        if col in keys:
            continue
        name = explicit.get(col) or matcher(col) or (_match_pair(col) if pairs else None)
        if name in wanted or name in pairs:
            if name in seen:
                raise StudyDataError(f"Columns {seen[name]!r} and {col!r} both look like item {name!r}.",
                                     hint="Drop one, or name them with columns={header: item}.")
            seen[name] = col
            renames[col] = name
    item_col = value_col = None
    if layout == "long" or (layout == "auto" and not renames):
        rest = df.drop(columns=keys)
        item_col = _find_column(rest, None, _ITEM_ALIASES, "item", layout == "long")
        value_col = _find_column(rest, None, _VALUE_ALIASES, "value", layout == "long")
    if item_col and value_col:
        df = _long_to_wide(df, pid, tsk, _line_offset, matcher, item_col, value_col)
        renames = {c: c for c in df.columns if c in wanted or c in pairs}
    else:
        df = df.rename(columns=renames)
    missing = [c for c in wanted if c not in df.columns]
    if missing:
        unmatched = [c for c in df.columns if c not in keys and c not in renames.values()]
        raise StudyDataError(
            f"Missing {instrument.upper()} item(s): {', '.join(missing)}.",
            hint=(f"Unrecognised columns: {', '.join(map(repr, unmatched))}. " if unmatched else "")
            + "Name them with columns={header: item}.")

    codes = _resolve_mapping(instrument, mapping)
    headers = [c for c, n in renames.items() if n in wanted]
    coded = scale or _infer_scale(df[list(wanted)], codes, instrument, headers)
    used, shift = _CODINGS.get(coded, (coded, 0))
    lo, hi, _step = TLX_SCALES[used]
    integer = used == "1-5"
    values, problems = _convert(df, wanted, codes, _line_offset, lo, hi, integer, shift,
                                check_labels=used == "1-5")
    present_pairs = [p for p in pairs if p in df.columns]
    choices = {}
    for p in present_pairs:
        a, b = p.split("_vs_")
        chosen = []
        for idx, cell in df[p].items():
            dim = None if pd.isna(cell) else (_match_tlx(cell) if normalize_label(cell) not in (a, b)
                                              else normalize_label(cell))
            if dim not in (a, b):
                problems.append(f"{_where(idx, _line_offset)}, column {p!r}: {cell!r} (expected {a!r} or {b!r})")
            chosen.append(dim)
        choices[p] = chosen
    if problems:
        what = "SUS answers (integers 1-5 or agreement labels)" if instrument == "sus" else \
            f"TLX answers (scale {used})"
        _raise_cells(problems, what, "Fix or remove those cells, or pass mapping={label: code}.")

    out = pd.DataFrame({"participant": df[pid].astype(str).str.strip().to_numpy()}, index=df.index)
    if tsk:
        out["task"] = df[tsk].astype(str).str.strip().to_numpy()
    key_cols = list(out.columns)
    dup = out.duplicated(key_cols, keep=False)
    if dup.any():
        where = [_where(i, _line_offset) for i in out.index[dup]]
        raise StudyDataError(
            f"Participant{'/task' if tsk else ''} appears more than once at {', '.join(where[:_MAX_LISTED])}.",
            hint="Each participant answers once per task; remove duplicates.")
    for col in wanted:
        out[col] = np.asarray(values[col], dtype=float)
        if integer:
            out[col] = out[col].astype("int64")
    for p in present_pairs:
        out[p] = choices[p]
    extras = [c for c in df.columns if c not in keys and c not in wanted and c not in present_pairs
              and c not in (item_col, value_col)]
    for c in extras:
        out[c] = df[c].to_numpy()
    out = out.reset_index(drop=True)
    out.attrs = {"instrument": instrument}
    if instrument == "tlx":
        out.attrs["scale"] = used
    if coded != used:
        out.attrs["codes"] = coded
    return out


def _infer_scale(block: pd.DataFrame, codes, instrument: str, headers) -> str:
    """The answers' scale, from a range in the item headers or from the numbers.

    Refuses (with the ``scale=`` to pass) what the data cannot decide: answers
    all between 0 and 5 that include 0 could be 0-based codes of a 1-5 form
    or very low marks on the 0-100 scale.
    """
    said = set()
    for h in headers:
        for a, b in _RANGE.findall(str(h)):
            said.add(f"{int(a)}-{int(b)}")
    allowed = ("1-5", "0-4") if instrument == "sus" else tuple(TLX_SCALES) + tuple(_CODINGS)
    said &= set(allowed)
    if len(said) == 1:
        return said.pop()
    nums = []
    for v in block.to_numpy().ravel():
        if pd.isna(v):
            continue
        text = str(v).strip()
        if _DECIMAL_COMMA.fullmatch(text):
            text = text.replace(",", ".")
        try:
            nums.append(float(text))
        except ValueError:
            pass  # a label, or a bad cell reported later
    if not nums:
        return "1-5"
    lo, hi = min(nums), max(nums)
    if instrument == "sus":
        if lo == 0 and hi <= 4:
            raise StudyDataError(
                "The SUS answers are numbers from 0 to 4, not the questionnaire's 1 to 5.",
                hint='If the export codes the five answers 0-4, pass scale="0-4"; otherwise fix the 0 cells.')
        return "1-5"
    if hi > 5:
        return "0-100"
    if lo >= 1:
        return "1-5"
    raise StudyDataError(
        f"The TLX answers are all between {lo:g} and {hi:g}: a 1-5 form exported as 0-4 codes, "
        "or very low marks on the 0-100 scale? The data cannot tell.",
        hint='Pass scale="0-4" (a 1-5 form coded 0-4), scale="1-5" or scale="0-100".')


def read_csv(path: str | os.PathLike, instrument: str = "sus", **kwargs) -> pd.DataFrame:
    """Read a questionnaire export (CSV) into the canonical table.

    Parameters
    ----------
    path : str or path-like
        The CSV file.
    instrument : {"sus", "tlx"}
        Which questionnaire it holds.
    **kwargs
        ``participant``, ``task``, ``columns``, ``mapping``, ``layout``, ``scale``
        as in :func:`from_frame`; ``sep`` (default: sniffed from the header
        among ``,`` ``;`` and tab) and ``encoding`` (default: UTF-8 with or
        without a byte-order mark, else Windows-1252) for reading the file.
        Blank rows are skipped (line numbers stay those of the file), and a
        Qualtrics export's two extra header rows are recognised.

    Returns
    -------
    pandas.DataFrame
        See :func:`from_frame`. Errors name file lines (line 1 is the header).

    Raises
    ------
    StudyDataError
        The file is missing or unreadable, or its contents are invalid.
    """
    sep = kwargs.pop("sep", None)
    given = "encoding" in kwargs
    encodings = [kwargs.pop("encoding")] if given else ["utf-8-sig", "cp1252"]
    name = os.fspath(path)
    if not os.path.isfile(name):
        raise StudyDataError(f"No such file: {name!r}.")
    with open(name, "rb") as fh:
        magic = fh.read(4)
    if magic.startswith(b"PK\x03\x04") or magic.startswith(b"\xd0\xcf\x11\xe0"):
        raise StudyDataError(f"{name!r} is an Excel workbook, not a CSV file.",
                             hint="Save it as CSV, or read it with pandas.read_excel and pass the table "
                                  "to from_frame().")
    if not given and magic[:2] in (b"\xff\xfe", b"\xfe\xff"):
        encodings = ["utf-16"]  # Excel's "Unicode text" export
    raw = None
    for enc in encodings:
        try:
            with open(name, encoding=enc, newline="") as fh:
                text = fh.read()
        except UnicodeDecodeError:
            continue
        except (OSError, LookupError) as exc:
            raise StudyDataError(f"Cannot read {name!r}: {exc}.") from None
        try:
            raw = pd.read_csv(io.StringIO(text), dtype=str, sep=sep or _sniff_sep(text),
                              skipinitialspace=True, skip_blank_lines=False)
        except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise StudyDataError(f"Cannot read {name!r} as CSV: {exc}.",
                                 hint="Check the separator (sep=...) and encoding (encoding=...).") from None
        break
    if raw is None:
        raise StudyDataError(f"Cannot decode {name!r} as {' or '.join(encodings)}.",
                             hint="Pass encoding=... (e.g. 'latin-1').")
    raw = _drop_blank_rows(raw)
    raw = _qualtrics_headers(raw, instrument)
    return from_frame(raw, instrument, _line_offset=2, **kwargs)


def _sniff_sep(text: str) -> str:
    """The separator of a CSV export: the most frequent of , ; tab outside quotes in its header."""
    header = re.sub(r'"[^"]*"', "", text.lstrip("\ufeff").split("\n", 1)[0])
    counts = {c: header.count(c) for c in (",", ";", "\t")}
    best = max(counts, key=counts.get)
    return best if counts[best] else ","


def _drop_blank_rows(raw: pd.DataFrame) -> pd.DataFrame:
    """Rows with no answer at all (blank lines, ",,,,"): dropped, line numbers kept."""
    blank = raw.apply(lambda col: col.isna() | (col.astype(str).str.strip() == "")).all(axis=1)
    return raw[~blank]


def _qualtrics_headers(raw: pd.DataFrame, instrument: str) -> pd.DataFrame:
    """Qualtrics exports have two more header rows: the question texts, then ``{"ImportId": ...}``.

    The question texts name the items (a matrix question's ``Q5_1`` header says
    nothing; its text "... - I think that I would like to use this system
    frequently" does), so they replace the short headers they identify; both
    rows are dropped.
    """
    top = raw.head(2)
    marks = [i for i, (_, row) in enumerate(top.iterrows())
             if row.astype(str).str.contains('"ImportId"', regex=False).any()]
    if not marks:
        return raw
    last = marks[0]
    matcher = _match_sus if _check_instrument(instrument) == "sus" else _match_tlx
    renames = {}
    if last >= 1:
        texts = raw.iloc[0]
        for col in raw.columns:
            text = texts[col]
            if not isinstance(text, str) or not text.strip():
                continue
            tail = re.split(r"\s+-\s+", text.strip())[-1]
            for cand in (tail, text):
                if matcher(cand) is not None and cand not in raw.columns:
                    renames[col] = cand
                    break
    return raw.iloc[last + 1:].rename(columns=renames)
