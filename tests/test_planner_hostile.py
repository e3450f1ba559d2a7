"""The LLM planner against hostile answers and dead servers: bounded in size and in time, finite numbers only."""
# ruff: noqa: F811  (pytest fixtures imported from test_planner are parameters here)
import json
import time

import pytest

from creator_nb.errors import PlannerError
from creator_nb.pipelines.anima.planner import MAX_ANSWER_CHARS, LLMPlanner, PlanRequest, plan_animation, read_plan_answer

from test_planner import _Server, _answer, _good, person  # noqa: F401  (the fixture and the local server)


def _req(model):
    return PlanRequest.from_model(model, "raise the left hand")


def test_a_million_keys_is_refused_at_once(person):
    req = _req(person)
    key = _answer(req)["keys"][1]
    t0 = time.perf_counter()
    with pytest.raises(PlannerError, match="1,000,000 keys"):
        read_plan_answer({"keys": [key] * 1_000_000}, req, "llm:test")
    assert time.perf_counter() - t0 < 10      # minutes before the sizes were checked first


def test_more_handles_than_the_model_has(person):
    req = _req(person)
    a = _answer(req)
    a["keys"][1]["positions"].update({f"extra{i}": [0, 0, 0] for i in range(10_000)})
    with pytest.raises(PlannerError, match="more handles"):
        read_plan_answer(a, req, "llm:test")


@pytest.mark.parametrize("value", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_numbers_in_the_text_are_refused(person, value):
    text = json.dumps(_answer(_req(person))).replace('"time": 1.0', f'"time": {value}', 1)
    with _Server(lambda body: text) as srv:
        planner = LLMPlanner(base_url=srv.url, model="m", api_key="k", timeout=5, retries=0)
        with pytest.raises(PlannerError, match="not a finite number"):
            plan_animation(person, "raise the left hand", planner)


def test_a_nan_time_given_as_data_is_refused(person):
    a = _answer(_req(person))
    a["keys"][1]["time"] = float("nan")
    with pytest.raises(PlannerError, match="finite"):
        read_plan_answer(a, _req(person), "llm:test")


def test_an_answer_too_long_to_read(person):
    with _Server(lambda body: "{" + " " * (MAX_ANSWER_CHARS + 10) + "}") as srv:
        planner = LLMPlanner(base_url=srv.url, model="m", api_key="k", timeout=10, retries=0)
        with pytest.raises(PlannerError, match="characters long"):
            plan_animation(person, "raise the left hand", planner)


def test_the_whole_call_keeps_to_its_timeout_across_retries(person):
    with _Server(_good, delay=3.0) as srv:
        planner = LLMPlanner(base_url=srv.url, model="m", api_key="k", timeout=1.0, retries=3)
        t0 = time.perf_counter()
        with pytest.raises(PlannerError, match="did not answer within 1 s"):
            plan_animation(person, "raise the left hand", planner)
        took = time.perf_counter() - t0
    # four attempts of 1 s each took 4 s and more; one budget for the call ends it after ~1 s
    assert took < 3.5, f"{took:.1f} s for a 1 s budget"
