"""A crash-safe local store of questionnaire responses (SQLite).

Every response carries a ``response_id`` generated when its form is shown.  The
table has ``UNIQUE(response_id)`` and responses go in with ``INSERT OR IGNORE``
inside one transaction, so

- a double click (or a re-run cell) submitting the same response inserts it once;
- a crash or kernel restart mid-write leaves either the whole response or none
  (SQLite's journal makes the transaction atomic and durable);
- a new :class:`ResponseStore` on the same file (after a restart) sees everything.

Each call opens and closes its own connection: nothing is held in memory.
"""
from __future__ import annotations

import contextlib
import hashlib
import hmac
import json
import math
import numbers
import os
import sqlite3
import uuid
from dataclasses import dataclass, field
from datetime import datetime, timezone

import numpy as np
import pandas as pd

from creator_nb.errors import StudyDataError
from creator_nb.study.instruments import SUS_COLUMNS, TLX_DIMENSIONS, TLX_PAIRS, pair_column

__all__ = ["Response", "ResponseStore", "new_response_id", "pseudonymize", "INSTRUMENTS"]

#: Instruments a response may belong to.
INSTRUMENTS = ("sus", "tlx", "tlx_pairs", "preference")

_SCHEMA = """
CREATE TABLE IF NOT EXISTS responses (
    response_id  TEXT NOT NULL UNIQUE,
    instrument   TEXT NOT NULL,
    participant  TEXT NOT NULL,
    task         TEXT NOT NULL DEFAULT '',
    submitted_at TEXT NOT NULL,
    answers      TEXT NOT NULL,
    meta         TEXT NOT NULL DEFAULT '{}'
)
"""


_ITEMS = {"sus": SUS_COLUMNS, "tlx": TLX_DIMENSIONS,
          "tlx_pairs": tuple(pair_column(a, b) for a, b in TLX_PAIRS)}

#: Column names of :meth:`ResponseStore.to_frame` tables that meta keys may not take.
RESERVED_META = frozenset({"participant", "task", "response_id", "submitted_at", "instrument", "answers",
                           "question", "choice", "option", "rank"}
                          | set(SUS_COLUMNS) | set(TLX_DIMENSIONS) | set(_ITEMS["tlx_pairs"]))


def _scalar(value, where: str):
    """A JSON scalar from a Python or numpy scalar (numpy ints/floats/bools/strings converted)."""
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        v = float(value)
        if not math.isfinite(v):
            raise StudyDataError(f"{where} is {v}, not a finite number.", hint="Store a number or leave it out.")
        return v
    raise StudyDataError(f"{where} is a {type(value).__name__} ({value!r:.40}), not a number or text.",
                         hint="Store numbers, text, True/False or None.")


def _check_answers(instrument: str, answers) -> dict:
    if not isinstance(answers, dict):
        raise StudyDataError(f"The answers of a {instrument} response must be a dict {{item: value}}, "
                             f"not a {type(answers).__name__}.",
                             hint="Pass e.g. {'sus1': 4, 'sus2': 2, ...}.")
    out = {}
    known = _ITEMS.get(instrument)
    for key, value in answers.items():
        if not isinstance(key, str) or not key.strip():
            raise StudyDataError(f"Answer key {key!r:.40} is not an item name.", hint="Use text keys.")
        if known is not None and key not in known:
            raise StudyDataError(f"{key!r} is not a {instrument} item.",
                                 hint=f"Use {', '.join(known[:3])} ... {known[-1]}.")
        where = f"answer {key!r}"
        if instrument == "preference" and isinstance(value, dict):
            ranks = {}
            for opt, rank in value.items():
                r = _scalar(rank, f"{where}, option {opt!r}")
                if not isinstance(opt, str) or isinstance(r, (bool, str)) or r is None or r != int(r):
                    raise StudyDataError(f"{where}: ranking {{option: rank}} needs text options and whole ranks.")
                ranks[opt] = int(r)
            out[key] = ranks
            continue
        v = _scalar(value, where)
        if instrument in ("sus", "tlx") and (isinstance(v, (str, bool))):
            raise StudyDataError(f"{where} is {v!r}, not a number.", hint="Store the answer's number.")
        if instrument in ("tlx_pairs", "preference") and v is not None and not isinstance(v, str):
            raise StudyDataError(f"{where} is {v!r}, not the chosen option's name.")
        out[key] = v
    return out


def _check_meta(meta) -> dict:
    if meta is None:
        return {}
    if not isinstance(meta, dict):
        raise StudyDataError(f"A response's meta must be a dict, not a {type(meta).__name__}.")
    out = {}
    for key, value in meta.items():
        if not isinstance(key, str):
            raise StudyDataError(f"Meta key {key!r:.40} is not text.")
        if key in RESERVED_META:
            raise StudyDataError(f"Meta key {key!r} would hide the {key!r} column of the response tables.",
                                 hint=f"Rename it (e.g. 'meta_{key}').")
        out[key] = _scalar(value, f"meta {key!r}")
    return out


def _check_id(value, what: str, required: bool) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        if required:
            raise StudyDataError(f"A response needs a {what} id, not None.",
                                 hint="Give every participant a (pseudonymous) id.")
        return ""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (str, numbers.Integral)):
        raise StudyDataError(f"The {what} id must be text or a whole number, not {type(value).__name__}.")
    text = str(value).strip()
    if required and not text:
        raise StudyDataError(f"A response needs a {what} id.")
    return text


def new_response_id() -> str:
    """A fresh random response id (UUID4 hex)."""
    return uuid.uuid4().hex


def pseudonymize(name: str, salt: str, prefix: str = "P-") -> str:
    """A stable pseudonymous participant id: a keyed hash of the real name.

    Parameters
    ----------
    name : str
        Something identifying (a name, an e-mail); it is never stored.
    salt : str
        A study secret kept apart from the data; the same salt gives the same id.
    prefix : str
        Prepended to the id.

    Returns
    -------
    str
        ``prefix`` + 10 hex digits of HMAC-SHA256(salt, normalised name).
    """
    if not str(name).strip() or not str(salt):
        raise StudyDataError("pseudonymize needs a non-empty name and salt.")
    key = " ".join(str(name).lower().split()).encode()
    return prefix + hmac.new(str(salt).encode(), key, hashlib.sha256).hexdigest()[:10]


@dataclass(frozen=True)
class Response:
    """One submitted questionnaire.

    Parameters
    ----------
    instrument : str
        One of :data:`INSTRUMENTS`.
    participant : str
        Pseudonymous participant id.
    answers : dict
        ``{item: value}``: SUS ``sus1``..``sus10`` -> 1-5; TLX dimension -> rating;
        ``tlx_pairs`` ``a_vs_b`` -> chosen dimension; ``preference`` question key ->
        chosen option (str) or ``{option: rank}``.
    task : str
        Task or condition ('' for none).
    response_id : str
        Generated when the form was shown.
    submitted_at : str
        ISO 8601 UTC timestamp.
    meta : dict
        Anything else about the participant (``{"gender": "f", "scale": "1-5"}``).
    """

    instrument: str
    participant: str
    answers: dict
    task: str = ""
    response_id: str = field(default_factory=new_response_id)
    submitted_at: str = field(default_factory=lambda: datetime.now(timezone.utc).isoformat())
    meta: dict = field(default_factory=dict)


class ResponseStore:
    """Responses in a local SQLite file, appended atomically, deduplicated by id.

    Parameters
    ----------
    path : str or path-like
        The database file; created (with its folder) if missing.
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        folder = os.path.dirname(os.path.abspath(self.path))
        os.makedirs(folder, exist_ok=True)
        if os.path.isdir(self.path):
            raise StudyDataError(f"The response store {self.path!r} is a folder.",
                                 hint="Pass the path of a file, e.g. 'responses.db'.")
        with self._connect() as con:
            con.execute(_SCHEMA)
            cols = [r[1] for r in con.execute("PRAGMA table_info(responses)")]
        expected = ["response_id", "instrument", "participant", "task", "submitted_at", "answers", "meta"]
        if cols != expected:
            raise StudyDataError(f"{self.path!r} has a 'responses' table that is not a response store's "
                                 f"(columns {cols}).", hint="Pass another path.")

    @contextlib.contextmanager
    def _connect(self):
        try:
            con = sqlite3.connect(self.path, timeout=30)
        except sqlite3.Error as exc:
            raise StudyDataError(f"Cannot open the response store {self.path!r}: {exc}.",
                                 hint="Pass the path of a new or existing store file.") from None
        try:
            try:
                con.execute("PRAGMA synchronous=FULL")
                with con:  # one transaction: committed on success, rolled back on error
                    yield con
            except sqlite3.DatabaseError as exc:
                if isinstance(exc, sqlite3.IntegrityError):
                    raise
                raise StudyDataError(
                    f"{self.path!r} is not a response store ({exc}).",
                    hint="It is not an SQLite database made by ResponseStore: pass another path; "
                         "the file was left as it was.") from None
        finally:
            con.close()

    def add(self, response: Response) -> bool:
        """Store a response unless one with its id is already stored.

        Parameters
        ----------
        response : Response

        Returns
        -------
        bool
            True if it was inserted, False if its ``response_id`` was already there.
        """
        if not isinstance(response, Response):
            raise StudyDataError(f"add() takes a Response, not a {type(response).__name__}.")
        if response.instrument not in INSTRUMENTS:
            raise StudyDataError(f"Unknown instrument {response.instrument!r}.",
                                 hint=f"Use one of {', '.join(INSTRUMENTS)}.")
        participant = _check_id(response.participant, "participant", True)
        task = _check_id(response.task, "task", False)
        answers = _check_answers(response.instrument, response.answers)
        meta = _check_meta(response.meta)
        rid = _check_id(response.response_id, "response", True)
        with self._connect() as con:
            cur = con.execute(
                "INSERT OR IGNORE INTO responses VALUES (?, ?, ?, ?, ?, ?, ?)",
                (rid, response.instrument, participant, task, str(response.submitted_at),
                 json.dumps(answers, sort_keys=True), json.dumps(meta, sort_keys=True)))
            return cur.rowcount == 1

    def responses(self, instrument: str | None = None) -> list[Response]:
        """All stored responses in submission order, optionally of one instrument."""
        sql = "SELECT response_id, instrument, participant, task, submitted_at, answers, meta FROM responses"
        args = ()
        if instrument is not None:
            sql, args = sql + " WHERE instrument = ?", (instrument,)
        with self._connect() as con:
            rows = con.execute(sql + " ORDER BY rowid", args).fetchall()
        out = []
        for r in rows:
            try:
                answers, meta = json.loads(r[5]), json.loads(r[6])
            except (TypeError, ValueError):
                raise StudyDataError(f"Response {r[0]} in {self.path!r} is not readable JSON.",
                                     hint="The file was changed by another program; delete that row.") from None
            out.append(Response(instrument=r[1], participant=r[2], task=r[3], response_id=r[0],
                                submitted_at=r[4], answers=answers, meta=meta))
        return out

    def __len__(self) -> int:
        with self._connect() as con:
            return con.execute("SELECT COUNT(*) FROM responses").fetchone()[0]

    def to_frame(self, instrument: str) -> pd.DataFrame:
        """Stored responses as an analysis table.

        Parameters
        ----------
        instrument : {"sus", "tlx", "tlx_pairs", "choice", "ranking"}
            ``sus``/``tlx``/``tlx_pairs``: one row per response with ``participant``,
            ``task``, the item columns, ``response_id``, ``submitted_at`` and meta keys.
            ``choice``/``ranking``: the preference answers, long (``question``,
            ``choice``) or (``question``, ``option``, ``rank``).

        Returns
        -------
        pandas.DataFrame
        """
        items = {"sus": SUS_COLUMNS, "tlx": TLX_DIMENSIONS,
                 "tlx_pairs": tuple(pair_column(a, b) for a, b in TLX_PAIRS)}
        if instrument in ("choice", "ranking"):
            return self._preference_frame(instrument)
        if instrument not in items:
            raise StudyDataError(f"Unknown instrument {instrument!r}.",
                                 hint="Use sus, tlx, tlx_pairs, choice or ranking.")
        rows = []
        for r in self.responses(instrument):
            if not isinstance(r.answers, dict):  # written by an older version that did not check
                raise StudyDataError(f"Response {r.response_id} has answers of type {type(r.answers).__name__}, "
                                     "not a dict.", hint="Delete that row from the store file.")
            meta = {(f"meta_{k}" if k in RESERVED_META else k): v for k, v in (r.meta or {}).items()}
            rows.append({"participant": r.participant, "task": r.task,
                         **{c: r.answers.get(c) for c in items[instrument]},
                         "response_id": r.response_id, "submitted_at": r.submitted_at, **meta})
        df = pd.DataFrame(rows, columns=None if rows else ["participant", "task", *items[instrument]])
        if "scale" in df.columns and df["scale"].nunique() == 1:
            df.attrs["scale"] = df["scale"].iloc[0]
        if not df.empty and (df["task"] == "").all():
            df = df.drop(columns="task")
        return df

    def _preference_frame(self, kind: str) -> pd.DataFrame:
        rows = []
        for r in self.responses("preference"):
            base = {"participant": r.participant, "task": r.task, **r.meta}
            for q, ans in r.answers.items():
                if kind == "choice" and isinstance(ans, str):
                    rows.append({**base, "question": q, "choice": ans})
                elif kind == "ranking" and isinstance(ans, dict):
                    rows.extend({**base, "question": q, "option": o, "rank": int(k)} for o, k in ans.items())
        cols = ["participant", "task", "question"] + (["choice"] if kind == "choice" else ["option", "rank"])
        df = pd.DataFrame(rows, columns=None if rows else cols)
        return df.drop(columns="task") if not df.empty and (df["task"] == "").all() else df
