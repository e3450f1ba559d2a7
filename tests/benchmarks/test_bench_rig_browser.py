"""Smoke test of benchmarks/bench_rig_browser.py's kernel code (no browser started, nothing timed)."""
from __future__ import annotations

BENCH_NAME = "bench_rig_browser"


def test_the_kernel_code_defines_the_rig_click_helpers(bench):
    compile(bench.KERNEL_SETUP, "KERNEL_SETUP", "exec")
    for name in ("_bench_unrig", "_bench_wrap_rig", "_bench_setup", "_bench_burst"):
        assert f"def {name}(" in bench.KERNEL_SETUP


def test_the_rig_click_helpers_place_nine_joints_and_time_the_handler(bench):
    from creator_nb.widgets import CreatorApp

    ns = {"app": CreatorApp.with_example("bear", make=True)}
    exec(bench.KERNEL_SETUP, ns)
    info = ns["_bench_unrig"]()
    assert info["placed"] == 9 and info["nv"] > 0
    assert ns["app"].rig_panel.rig()
    b = ns["_bench"]
    assert b["rig_end"] >= b["rig_start"]
    t = ns["app"].rig_panel.last_timing
    assert set(t) == {"total_ms", "weights_ms", "skeleton_ms", "drawing_ms"}
    assert t["total_ms"] >= t["weights_ms"] + t["skeleton_ms"] > 0


def test_the_websocket_hook_is_a_script_that_describes_kernel_messages(bench):
    # the page's hook (run by Chromium): it wraps WebSocket and reads the v1 protocol's parts
    hook = bench.WS_HOOK
    assert "window.WebSocket = function" in hook and "getBigUint64" in hook
    assert hook.count("(") == hook.count(")") and hook.count("{") == hook.count("}")
