"""Questionnaire forms as ipywidgets: NASA-TLX, TLX pairwise weights, SUS, preferences.

Each form is a :class:`ipywidgets.VBox`.  A ``response_id`` is drawn when the form
is built (and again by "Next participant"), so pressing *Submit* twice stores the
response once (:class:`~creator_nb.study.store.ResponseStore` ignores a known id).
Answers that were not given are named in the status line and nothing is stored.

Test without a browser: set the input widgets' ``value`` and call
``form.submit.click()``; then read the store.
"""
from __future__ import annotations

import html

import ipywidgets as w

from creator_nb.errors import StudyDataError
from creator_nb.study.instruments import (
    MAGICTOON_QUESTIONS,
    SUS_COLUMNS,
    SUS_ITEMS,
    TLX_DESCRIPTIONS,
    TLX_DIMENSIONS,
    TLX_LABELS,
    TLX_PAIRS,
    TLX_SCALES,
    ChoiceQuestion,
    RankingQuestion,
    pair_column,
)
from creator_nb.study.store import Response, ResponseStore, new_response_id

__all__ = ["TLXForm", "TLXPairsForm", "SUSForm", "PreferenceForm"]

_AGREE = ("Strongly disagree", "Disagree", "Neutral", "Agree", "Strongly agree")


class _Form(w.VBox):
    """Shared parts: participant/task fields, submit and next buttons, status line."""

    instrument = ""

    def __init__(self, store: ResponseStore, *, title: str, participant: str = "", task: str = "",
                 tasks=None, meta: dict | None = None):
        if not isinstance(store, ResponseStore):
            raise StudyDataError("A form needs a ResponseStore to write to.")
        self.store = store
        self.meta = dict(meta or {})
        self.participant = w.Text(value=participant, description="Participant",
                                  placeholder="pseudonymous id, e.g. P-01")
        if tasks:
            self.task = w.Dropdown(options=list(tasks), value=task or list(tasks)[0], description="Task")
        else:
            self.task = w.Text(value=task, description="Task", placeholder="optional")
        self.submit = w.Button(description="Submit", button_style="primary", icon="check")
        self.next = w.Button(description="Next participant", icon="user-plus", disabled=True)
        self.status = w.HTML()
        self.submit.on_click(self._on_submit)
        self.next.on_click(lambda _: self.reset())
        self.response_id = new_response_id()
        self.last_response: Response | None = None
        super().__init__([w.HTML(f"<h3>{html.escape(title)}</h3>"),
                          w.HBox([self.participant, self.task]),
                          *self._item_rows(),
                          w.HBox([self.submit, self.next]), self.status])

    # subclasses fill these in
    def _item_rows(self) -> list:  # pragma: no cover - abstract
        raise NotImplementedError

    def _answers(self) -> tuple[dict, list[str]]:  # pragma: no cover - abstract
        raise NotImplementedError

    def _inputs(self) -> list:
        return list(self.items.values())

    def _clear(self) -> None:
        for box in self._inputs():
            box.value = None

    def _extra_meta(self) -> dict:
        return {}

    def _on_submit(self, _button=None) -> None:
        pid = self.participant.value.strip()
        answers, missing = self._answers()
        if not pid:
            missing = ["participant id"] + missing
        if missing:
            self.status.value = ("<span style='color:#b00'>Please answer: "
                                 f"{html.escape(', '.join(missing))}.</span>")
            return
        response = Response(instrument=self.instrument, participant=pid, task=str(self.task.value or ""),
                            answers=answers, response_id=self.response_id,
                            meta={**self.meta, **self._extra_meta()})
        inserted = self.store.add(response)
        self.last_response = response
        for box in [self.participant, self.task, self.submit, *self._inputs()]:
            box.disabled = True
        self.next.disabled = False
        word = "Saved" if inserted else "Already saved"
        self.status.value = f"<span style='color:#070'>{word} (response {response.response_id[:8]}). Thank you!</span>"

    def reset(self) -> None:
        """Clear the answers and draw a new response id for the next participant."""
        self.response_id = new_response_id()
        self._clear()
        self.participant.value = ""
        for box in [self.participant, self.task, self.submit, *self._inputs()]:
            box.disabled = False
        self.next.disabled = True
        self.status.value = ""


class TLXForm(_Form):
    """NASA-TLX: the six workload scales for one task.

    Parameters
    ----------
    store : ResponseStore
        Where submitted responses go.
    scale : {"0-100", "0-10", "1-5"}
        The original 0-100 form in 5-point steps (sliders), a 0-10 line read to 0.1 (sliders), or the 1-5 form
        CREATOR used (buttons).
    participant, task : str
        Initial participant id and task.
    tasks : sequence of str, optional
        Offer these tasks in a dropdown.
    meta : dict, optional
        Stored with every response (``{"gender": "f"}``).

    Notes
    -----
    A slider counts as answered once it has been moved (a participant who wants
    the middle value moves it away and back); untouched sliders are named.
    """

    instrument = "tlx"

    def __init__(self, store: ResponseStore, scale: str = "0-100", **kwargs):
        if scale not in TLX_SCALES:
            raise StudyDataError(f"Unknown TLX scale {scale!r}.", hint='Use "0-100", "0-10" or "1-5".')
        self.scale = scale
        lo, hi, step = TLX_SCALES[scale]
        self.items: dict[str, w.ValueWidget] = {}
        self._touched: set[str] = set()
        for dim in TLX_DIMENSIONS:
            if scale != "1-5":
                slider = w.IntSlider if scale == "0-100" else w.FloatSlider
                box = slider(value=(lo + hi) / 2, min=lo, max=hi, step=step, continuous_update=False,
                             readout=True, layout=w.Layout(width="420px"))
                box.observe(lambda change, d=dim: self._touched.add(d), names="value")
            else:
                box = w.ToggleButtons(options=[(str(v), v) for v in range(lo, hi + 1)], value=None,
                                      style={"button_width": "48px"})
            self.items[dim] = box
        kwargs.setdefault("title", f"NASA-TLX ({scale})")
        super().__init__(store, **kwargs)

    def _item_rows(self):
        low, high = ("Perfect", "Failure") if self.scale != "1-5" else ("Very low", "Very high")
        rows = []
        for dim, box in self.items.items():
            ends = (low, high) if dim == "performance" else ("Very low", "Very high")
            rows.append(w.VBox([w.HTML(f"<b>{TLX_LABELS[dim]}</b>: {html.escape(TLX_DESCRIPTIONS[dim])}"),
                                w.HBox([w.Label(ends[0]), box, w.Label(ends[1])])]))
        return rows

    def _answers(self):
        answers, missing = {}, []
        for dim, box in self.items.items():
            answered = box.value is not None and (self.scale == "1-5" or dim in self._touched)
            if answered:
                answers[dim] = int(box.value) if self.scale != "0-10" else round(float(box.value), 1)
            else:
                missing.append(TLX_LABELS[dim])
        return answers, missing

    def _clear(self):
        for box in self.items.values():
            box.value = None if self.scale == "1-5" else (box.min + box.max) / 2
        self._touched.clear()

    def _extra_meta(self):
        return {"scale": self.scale}


class TLXPairsForm(_Form):
    """The 15 pairwise comparisons of the weighted NASA-TLX ("which contributed more?")."""

    instrument = "tlx_pairs"

    def __init__(self, store: ResponseStore, **kwargs):
        self.items = {pair_column(a, b): w.ToggleButtons(options=[(TLX_LABELS[a], a), (TLX_LABELS[b], b)],
                                                          value=None, style={"button_width": "150px"})
                      for a, b in TLX_PAIRS}
        kwargs.setdefault("title", "NASA-TLX: which contributed more to the workload?")
        super().__init__(store, **kwargs)

    def _item_rows(self):
        return [w.HBox([w.Label(f"{i}."), box]) for i, box in enumerate(self.items.values(), start=1)]

    def _answers(self):
        answers = {k: b.value for k, b in self.items.items() if b.value is not None}
        missing = [f"pair {i}" for i, (k, b) in enumerate(self.items.items(), start=1) if b.value is None]
        return answers, missing


class SUSForm(_Form):
    """The System Usability Scale: ten items, 1 (strongly disagree) to 5 (strongly agree).

    Parameters
    ----------
    store : ResponseStore
    items : sequence of 10 str, optional
        Item wordings (default the standard ones; CREATOR said "tool" for item 1).
    **kwargs
        ``participant``, ``task``, ``tasks``, ``meta`` as in :class:`TLXForm`.
    """

    instrument = "sus"

    def __init__(self, store: ResponseStore, items=SUS_ITEMS, **kwargs):
        if len(items) != 10:
            raise StudyDataError(f"SUS has ten items, got {len(items)}.")
        self.texts = tuple(items)
        self.items = {c: w.ToggleButtons(options=[(str(v), v) for v in range(1, 6)], value=None,
                                         tooltips=list(_AGREE), style={"button_width": "48px"})
                      for c in SUS_COLUMNS}
        kwargs.setdefault("title", "System Usability Scale")
        super().__init__(store, **kwargs)

    def _item_rows(self):
        head = w.HTML("<i>1 = strongly disagree ... 5 = strongly agree</i>")
        return [head] + [w.VBox([w.HTML(f"<b>Q{i}</b> {html.escape(t)}"), b])
                         for i, (t, b) in enumerate(zip(self.texts, self.items.values()), start=1)]

    def _answers(self):
        answers = {c: int(b.value) for c, b in self.items.items() if b.value is not None}
        return answers, [f"Q{i}" for i, b in enumerate(self.items.values(), start=1) if b.value is None]


class PreferenceForm(_Form):
    """Single-choice and ranking questions (default: MagicToon's Q1-Q5).

    Parameters
    ----------
    store : ResponseStore
    questions : sequence of ChoiceQuestion or RankingQuestion
    **kwargs
        ``participant``, ``task``, ``tasks``, ``meta`` as in :class:`TLXForm`.
    """

    instrument = "preference"

    def __init__(self, store: ResponseStore, questions=MAGICTOON_QUESTIONS, **kwargs):
        self.questions = tuple(questions)
        self.items: dict[str, object] = {}
        for q in self.questions:
            if isinstance(q, ChoiceQuestion):
                self.items[q.key] = w.RadioButtons(options=list(q.options), value=None)
            elif isinstance(q, RankingQuestion):
                n = len(q.options)
                self.items[q.key] = {o: w.Dropdown(options=[("-", None)] + [(str(r), r) for r in range(1, n + 1)],
                                                   value=None, description=o, layout=w.Layout(width="220px"))
                                     for o in q.options}
            else:
                raise StudyDataError(f"Not a question: {q!r}.", hint="Use ChoiceQuestion or RankingQuestion.")
        kwargs.setdefault("title", "Your preferences")
        super().__init__(store, **kwargs)

    def _item_rows(self):
        rows = []
        for q in self.questions:
            box = self.items[q.key]
            body = box if isinstance(box, w.Widget) else w.VBox(list(box.values()))
            hint = " <i>(1 = highest)</i>" if isinstance(q, RankingQuestion) else ""
            rows.append(w.VBox([w.HTML(f"<b>{q.key}</b> {html.escape(q.text)}{hint}"), body]))
        return rows

    def _answers(self):
        answers, missing = {}, []
        for q in self.questions:
            box = self.items[q.key]
            if isinstance(q, ChoiceQuestion):
                if box.value is None:
                    missing.append(q.key)
                else:
                    answers[q.key] = box.value
            else:
                ranks = {o: d.value for o, d in box.items()}
                if sorted(r for r in ranks.values() if r is not None) != list(range(1, len(ranks) + 1)):
                    missing.append(f"{q.key} (give each rank 1-{len(ranks)} once)")
                else:
                    answers[q.key] = ranks
        return answers, missing

    def _inputs(self):
        out = []
        for box in self.items.values():
            out.extend([box] if isinstance(box, w.Widget) else box.values())
        return out
