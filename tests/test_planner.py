"""Prompt -> plan: the offline planner, and the LLM planner over real HTTP against a local chat-completions server."""
from __future__ import annotations

import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
import pytest

from creator_nb.pipelines.anima.examples import label_person, person_model
from creator_nb.errors import CreatorError, PlannerError
from creator_nb.model.handles import Handles
from creator_nb.pipelines.anima.planner import (
    LLMPlanner,
    OfflinePlanner,
    PlanRequest,
    PlannerCancelled,
    animate,
    parse_prompt,
    plan_animation,
    read_plan_answer,
)
from creator_nb.model.scene import Model

CLAP = "make the model's hands clap while having his left leg move forward and right leg move backwards."


@pytest.fixture(scope="module")
def person():
    model = person_model(target_vertices=1200)
    label_person(model)
    return model


def fresh(person):
    m = Model(name="p", V=person.V, F=person.F, UV=person.UV, texture=person.texture)
    h = Handles()
    for lab in person.handles.labels:
        h.add(lab, person.handles.vertices(lab), person.V)
    m.handles = h
    return m


# -- offline -----------------------------------------------------------------------
def test_clap_moves_the_hands_toward_each_other(person):
    plan = OfflinePlanner().plan(PlanRequest.from_model(person, CLAP))
    L, R = plan.positions["left hand"], plan.positions["right hand"]
    gap = np.linalg.norm(L - R, axis=1)
    assert gap[0] == pytest.approx(np.linalg.norm(person.handles.centroid("left hand", rest=True)
                                                  - person.handles.centroid("right hand", rest=True)))
    assert gap.min() < 0.25 * gap[0]                       # they (nearly) meet ...
    assert np.any(np.diff(gap) < 0) and np.any(np.diff(gap) > 0)   # ... and part again: a clap, not a pose
    # left foot forward (+z, towards the viewer), right foot back; torso and head still
    assert plan.positions["left foot"][-1, 2] > plan.positions["left foot"][0, 2]
    assert plan.positions["right foot"][-1, 2] < plan.positions["right foot"][0, 2]
    np.testing.assert_allclose(plan.positions["torso"], plan.positions["torso"][:1].repeat(len(plan.times), 0))
    assert any("held still" in n for n in plan.notes)


def test_animate_stores_keys_and_frames_follow(person):
    from creator_nb.pipelines.anima.deformer import HandleDeformer
    m = fresh(person)
    plan = animate(m, CLAP)
    h = m.handles
    assert np.array_equal(h.key_times, plan.times) and h.key_bc.shape == (len(plan.times), len(h.b), 3)
    # every vertex of a handle moves by its label's displacement
    rows = h.indices("left hand")
    d = h.key_bc[1, rows] - h.rest[rows]
    np.testing.assert_allclose(d, d[:1].repeat(len(rows), 0))
    # at a key on a frame (the first clap; in-between keys of an arm's swing need not be on one)
    k = int(np.argmin(np.linalg.norm(plan.positions["left hand"] - plan.positions["right hand"], axis=1)))
    assert float(plan.times[k] * 24).is_integer()
    U = HandleDeformer(m).at_time(plan.times[k], fps=24)
    np.testing.assert_array_equal(U[h.b], h.key_bc[k])


@pytest.mark.parametrize("prompt, label, axis, sign", [
    ("raise the left hand", "left hand", 1, +1),
    ("lower the right hand", "right hand", 1, -1),
    ("kick with the right foot", "right foot", 2, +1),
    ("jump", "head", 1, +1),
    ("nod", "head", 2, +1),
    ("move the right leg back", "right foot", 2, -1),
    ("wave the left hand", "left hand", 1, +1),
])
def test_verbs_move_the_named_part(person, prompt, label, axis, sign):
    plan = OfflinePlanner().plan(PlanRequest.from_model(person, prompt))
    P = plan.positions[label]
    moved = P[:, axis] - P[0, axis]
    assert sign * moved.max(initial=0) > 0 or sign * moved.min(initial=0) > 0
    assert np.abs(P - P[0]).max() < 0.6 * np.ptp(person.V, axis=0).max()   # sensible magnitudes


def test_walk_alternates_feet(person):
    plan = OfflinePlanner().plan(PlanRequest.from_model(person, "walk"))
    zl = plan.positions["left foot"][:, 2] - plan.positions["left foot"][0, 2]
    zr = plan.positions["right foot"][:, 2] - plan.positions["right foot"][0, 2]
    assert np.all(zl[1:] * zr[1:] < 0)


def test_turn_rotates_about_vertical(person):
    plan = OfflinePlanner().plan(PlanRequest.from_model(person, "turn around"))
    for lab in ("left hand", "head", "torso"):
        P = plan.positions[lab]
        assert np.isclose(P[-1, 1], P[0, 1])                      # about the vertical axis
    r0 = np.linalg.norm((plan.positions["left hand"][0] - plan.positions["right hand"][0]))
    r1 = np.linalg.norm((plan.positions["left hand"][-1] - plan.positions["right hand"][-1]))
    assert np.isclose(r0, r1) and not np.allclose(plan.positions["left hand"][-1], plan.positions["left hand"][0])
    head = OfflinePlanner().plan(PlanRequest.from_model(person, "turn the head left")).positions["head"]
    assert head[-1, 0] > head[0, 0]                               # leans to its left (+x)


def test_side_from_position_when_labels_have_none():
    V = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1, 0], [0, -1, 0]])
    req = PlanRequest(["hand", "hand 2", "head", "torso"], V, "raise the left hand", 2.0, np.zeros(3))
    plan = OfflinePlanner().plan(req)
    assert plan.positions["hand"][-1, 1] > 0 and plan.positions["hand 2"][-1, 1] == 0   # left is +x


def test_unknown_part_is_a_clear_error(person):
    with pytest.raises(PlannerError, match="tail") as info:
        OfflinePlanner().plan(PlanRequest.from_model(person, "wag the tail"))
    assert isinstance(info.value, CreatorError) and "left hand" in str(info.value) and info.value.hint
    with pytest.raises(PlannerError, match="no motion"):
        OfflinePlanner().plan(PlanRequest.from_model(person, "be happy"))
    with pytest.raises(PlannerError, match="empty"):
        plan_animation(person, "   ")


def test_no_handles_is_an_error(person):
    m = Model(name="x", V=person.V, F=person.F)
    with pytest.raises(PlannerError, match="no labelled handles"):
        plan_animation(m, "clap")


def test_parse_prompt_clauses():
    c = parse_prompt(CLAP)
    assert [(x.verb, x.part, x.side) for x in c] == [("clap", "hand", None), ("move", "leg", "left"),
                                                       ("move", "leg", "right")]


# -- answers read as data ----------------------------------------------------------
def _answer(req, lift=0.3):
    keys = []
    for t, dy in [(0.0, 0.0), (1.0, lift), (2.0, 0.0)]:
        pos = {lab: [float(p[0]), float(p[1] + (dy if lab == "left hand" else 0)), float(p[2])]
               for lab, p in zip(req.labels, req.positions)}
        keys.append({"time": t, "positions": pos})
    return {"keys": keys, "notes": "raise the left hand"}


@pytest.mark.parametrize("mutate, words", [
    (lambda a: a.pop("keys"), "keys"),
    (lambda a: a["keys"][0].update(time="soon"), "time"),
    (lambda a: a["keys"][1]["positions"].update({"left hand": [1, 2]}), "positions"),
    (lambda a: a["keys"][1]["positions"].update({"tail": [0, 0, 0]}), "do not exist"),
    (lambda a: a["keys"][1].update(time=0.0), "same time"),
    (lambda a: a["keys"][1]["positions"].update({"left hand": [1e6, 0, 0]}), "far away"),
])
def test_bad_answers_are_refused(person, mutate, words):
    req = PlanRequest.from_model(person, "raise the left hand")
    a = _answer(req)
    mutate(a)
    with pytest.raises(PlannerError, match=words):
        read_plan_answer(a, req, "llm:test")


# -- a local OpenAI-compatible server ------------------------------------------------
class _Server:
    """A chat-completions server on 127.0.0.1 (a free port) in a thread; stops by itself."""

    def __init__(self, behaviour, delay=0.0):
        outer = self
        self.requests = []

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                outer.requests.append((self.path, body))
                if delay:
                    time.sleep(delay)
                content = behaviour(body)
                reply = {"id": "chatcmpl-1", "object": "chat.completion", "created": 0, "model": body["model"],
                         "choices": [{"index": 0, "finish_reason": "stop",
                                      "message": {"role": "assistant", "content": content}}],
                         "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2}}
                data = json.dumps(reply).encode()
                try:
                    self.send_response(200)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_port}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
        self.timer = threading.Timer(60.0, self.close)   # bounded: never outlives a stuck test
        self.timer.daemon = True

    def __enter__(self):
        self.thread.start()
        self.timer.start()
        return self

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()

    def __exit__(self, *exc):
        self.timer.cancel()
        self.close()
        self.thread.join(5)


def _good(body):
    req_json = json.loads(body["messages"][-1]["content"])
    labels = [c["label"] for c in req_json["control_points"]]
    pos = np.array([c["position"] for c in req_json["control_points"]])
    req = PlanRequest(labels, pos, req_json["prompt"], req_json["model_height"], np.zeros(3))
    return "Here is the plan:\n```json\n" + json.dumps(_answer(req)) + "\n```"


def test_llm_planner_over_real_http(person):
    with _Server(_good) as srv:
        steps = []
        planner = LLMPlanner(base_url=srv.url, model="test-model", api_key="k", timeout=5, retries=0)
        plan = plan_animation(person, "raise the left hand", planner, progress=lambda f, m: steps.append((f, m)))
    assert plan.source == "llm:test-model" and len(plan.times) == 3
    assert plan.positions["left hand"][1, 1] == pytest.approx(
        person.handles.centroid("left hand", rest=True)[1] + 0.3, abs=1e-4)
    path, body = srv.requests[0]
    assert path.endswith("/chat/completions") and body["model"] == "test-model"
    sent = json.loads(body["messages"][-1]["content"])
    assert sent["prompt"] == "raise the left hand" and {c["label"] for c in sent["control_points"]} == set(
        person.handles.labels)
    assert steps[-1] == (1.0, "plan received")


def test_llm_environment_variables(monkeypatch, person):
    with _Server(_good) as srv:
        monkeypatch.setenv("OPENAI_BASE_URL", srv.url)
        monkeypatch.setenv("OPENAI_API_KEY", "from-env")
        monkeypatch.setenv("CREATOR_NB_LLM_MODEL", "env-model")
        plan = plan_animation(person, "raise the left hand", "llm")
    assert plan.source == "llm:env-model"


def test_slow_server_times_out_then_falls_back(person):
    with _Server(_good, delay=2.0) as srv:
        planner = LLMPlanner(base_url=srv.url, model="m", api_key="k", timeout=0.5, retries=0)
        with pytest.raises(PlannerError, match="did not answer within"):
            plan_animation(person, "raise the left hand", planner)
        plan = plan_animation(person, "raise the left hand", planner, fallback=True)
    assert plan.source == "offline" and "did not answer" in plan.notes[0]


def test_garbage_answer_retried_then_clear(person):
    with _Server(lambda body: "I am sorry, I cannot help with { that") as srv:
        planner = LLMPlanner(base_url=srv.url, model="m", api_key="k", timeout=5, retries=2)
        with pytest.raises(PlannerError, match="not JSON"):
            plan_animation(person, "raise the left hand", planner)
        assert len(srv.requests) == 3                           # one try and two retries
        plan = plan_animation(person, "raise the left hand", planner, fallback=True)
    assert plan.source == "offline"


def test_wrong_shape_answer(person):
    with _Server(lambda body: json.dumps({"frames": []})) as srv:
        planner = LLMPlanner(base_url=srv.url, model="m", api_key="k", timeout=5, retries=0)
        with pytest.raises(PlannerError, match="expected form"):
            plan_animation(person, "raise the left hand", planner)


def test_server_down(person):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    planner = LLMPlanner(base_url=f"http://127.0.0.1:{port}/v1", model="m", api_key="k", timeout=2, retries=0)
    with pytest.raises(PlannerError, match="cannot be reached") as info:
        plan_animation(person, "raise the left hand", planner)
    assert info.value.hint
    plan = plan_animation(person, "raise the left hand", planner, fallback=True)
    assert plan.source == "offline" and "cannot be reached" in plan.notes[0]


def test_cancel_while_waiting(person):
    answered = threading.Event()

    def slow(body):                       # the server answers only after its delay
        answered.set()
        return _good(body)

    with _Server(slow, delay=5.0) as srv:
        planner = LLMPlanner(base_url=srv.url, model="m", api_key="k", timeout=30, retries=0)
        cancel = threading.Event()
        threading.Timer(0.2, cancel.set).start()
        with pytest.raises(PlannerCancelled):
            plan_animation(person, "raise the left hand", planner, cancel=cancel, fallback=True)
        assert not answered.is_set(), "the call waited for the server's answer instead of the cancel"


def test_not_configured(monkeypatch, person):
    for var in ("OPENAI_BASE_URL", "OPENAI_API_KEY"):
        monkeypatch.delenv(var, raising=False)
    with pytest.raises(PlannerError, match="No LLM server"):
        plan_animation(person, "clap", "llm")


def _join_llm_workers(seconds=10.0):
    """Wait (bounded) for abandoned request threads, so none outlives the test."""
    end = time.monotonic() + seconds
    for t in [t for t in threading.enumerate() if t.name == "creator-nb-llm"]:
        t.join(max(0.0, end - time.monotonic()))


def test_cancel_returns_at_once_with_a_long_timeout(person):
    with _Server(_good, delay=3.0) as srv:
        planner = LLMPlanner(base_url=srv.url, model="m", api_key="k", timeout=90, retries=0)
        cancel = threading.Event()
        threading.Timer(0.3, cancel.set).start()
        t0 = time.perf_counter()
        with pytest.raises(PlannerCancelled):
            plan_animation(person, "raise the left hand", planner, cancel=cancel)
        waited = time.perf_counter() - t0
        assert waited < 0.3 + 0.5, waited            # not the answer's 3 s, nor the 90 s timeout
        _join_llm_workers()


def test_clapping_hands_meet_in_front_at_their_arms_length_and_the_torso_handle_is_the_torso():
    """The clap kept arms whole: hands pulled to their midpoint (nearer the shoulders than the arms
    are long) squeezed the arms into a free chest."""
    from creator_nb.pipelines.anima.examples import label_person, person_model
    from creator_nb.pipelines.anima.planner import SHOULDER_REACH, OfflinePlanner, PlanRequest

    model = person_model(target_vertices=1200)
    handles = label_person(model)
    V = model.V
    torso = V[handles.vertices("torso")]
    H = float(np.ptp(V[:, 1]))
    assert np.ptp(torso[:, 1]) > 0.2 * H                              # the torso's length, not a patch
    req = PlanRequest.from_model(model, "clap the hands")
    plan = OfflinePlanner(cycles=1).plan(req)
    for lab in ("left hand", "right hand"):
        i = req.labels.index(lab)
        P = req.positions[i]
        shoulder = np.array([req.center[0] + SHOULDER_REACH * (P[0] - req.center[0]), P[1], P[2]])
        gap = np.linalg.norm(plan.positions["left hand"] - plan.positions["right hand"], axis=1)
        meet = plan.positions[lab][int(np.argmin(gap))]
        assert abs(np.linalg.norm(meet - shoulder) / np.linalg.norm(P - shoulder) - 1) < 0.05
        assert meet[2] > req.center[2] + 0.5 * req.extent[2]            # in front of the body
        assert abs(meet[0] - req.center[0]) < 0.05 * H                   # together
