"""creator-nb: complete help, convert end to end and its start errors, app, study."""
from __future__ import annotations

import argparse
import json
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from creator_nb.cli.main import build_parser, main
from creator_nb.testsets.paper_photos import photo

REPO = Path(__file__).resolve().parents[2]


def subparsers(parser):
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return action.choices


def test_every_option_of_every_command_says_what_it_does_and_has_examples():
    p = build_parser()
    assert "examples:" in p.format_help()
    cmds = subparsers(p)
    assert set(cmds) == {"convert", "app", "study"}
    for name, sub in cmds.items():
        text = sub.format_help()
        assert "examples:" in text and f"creator-nb {name}" in text, name
        for a in sub._actions:
            if a.help is not argparse.SUPPRESS:
                assert a.help and len(a.help) > 15, (name, a.dest)


def test_help_runs_as_a_program():
    r = subprocess.run([sys.executable, "-m", "creator_nb.cli", "convert", "--help"], capture_output=True,
                       text=True, cwd=REPO, env={**__import__("os").environ, "PYTHONPATH": str(REPO)})
    assert r.returncode == 0 and "--resume" in r.stdout and "--scheduler" in r.stdout


@pytest.fixture
def folder(tmp_path):
    d = tmp_path / "drawings"
    d.mkdir()
    (d / "fig.jpg").write_bytes(photo("pencil-stick-figure", 0).jpeg)
    (d / "broken.png").write_bytes(b"no picture")
    return d


def test_convert_makes_the_files_and_reports_the_bad_one(folder, tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["convert", str(folder), str(out), "--motion", "jump", "--format", "glb,gif", "--size", "64"])
    text = capsys.readouterr()
    assert code == 1                                   # one input failed
    assert (out / "fig.glb").stat().st_size > 0 and (out / "fig.gif").stat().st_size > 0
    assert "broken" in text.out and "ImageError" not in text.out and "1 done" in text.out and "1 failed" in text.out
    doc = json.loads((out / "summary.json").read_text())
    assert {r["name"]: r["status"] for r in doc["records"]} == {"broken": "failed", "fig": "done"}
    assert main(["convert", str(folder / "fig.jpg"), str(out), "--motion", "jump", "--format", "glb,gif",
                 "--size", "64", "--resume", "-q"]) == 0
    assert json.loads((out / "summary.json").read_text())["counts"]["skipped"] == 1


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("case, match", [
    ("empty", "holds no photos"),
    ("unwritable", "cannot write in the output folder"),
    ("collide", "would write the same outputs"),
    ("gif-no-motion", "show a motion"),
    ("scheduler", "no Dask scheduler answers"),
    ("both", "--workers and --scheduler were both given"),
])
def test_a_run_that_cannot_start_says_why_and_writes_nothing(tmp_path, capsys, case, match):
    d = tmp_path / "in"
    d.mkdir()
    out = tmp_path / "out"
    args = []
    if case != "empty":
        (d / "a.jpg").write_bytes(photo("pencil-stick-figure", 0).jpeg)
    if case == "unwritable":
        (tmp_path / "file").write_text("x")
        out = tmp_path / "file" / "out"
    if case == "collide":
        (d / "a.png").write_bytes(b"x")
    if case == "gif-no-motion":
        args = ["--format", "gif"]
    if case == "scheduler":
        args = ["--scheduler", f"tcp://127.0.0.1:{free_port()}"]
    if case == "both":
        args = ["--scheduler", "tcp://127.0.0.1:1", "--workers", "2"]
    assert main(["convert", str(d), str(out), *args]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") >= 2          # the message, then the hint
    assert not out.exists() or [p.name for p in out.iterdir()] == []


class AppArgs:
    port, ip, no_browser, voila, print_command = 8899, "127.0.0.1", True, False, True


def test_app_copies_the_app_notebook_and_keeps_a_changed_copy(tmp_path, capsys):
    assert main(["app", "--dir", str(tmp_path), "--port", "8899", "--print-command"]) == 0
    cmd = capsys.readouterr().out.split()
    nb = tmp_path / "app.ipynb"
    assert nb.read_bytes() == (REPO / "notebooks" / "app.ipynb").read_bytes()
    assert cmd[1:4] == ["-m", "jupyter", "lab"] and str(nb) in cmd and "--port=8899" in cmd
    nb.write_text(nb.read_text().replace("bear", "cat"))
    main(["app", "--dir", str(tmp_path), "--print-command"])
    assert "cat" in nb.read_text()                       # the user's copy is kept
    assert main(["app", "--dir", str(tmp_path), "--voila", "--print-command"]) == 0
    out = capsys.readouterr().out
    assert "-m voila" in out and str(tmp_path / "classroom.ipynb") in out


def sus_csv(path, rows):
    head = "participant," + ",".join(f"Q{i}" for i in range(1, 11))
    path.write_text(head + "\n" + "\n".join(f"p{i}," + ",".join(map(str, r)) for i, r in enumerate(rows)) + "\n")
    return path


def test_study_scores_and_plots_a_sus_export(tmp_path, capsys):
    from creator_nb.study import read_csv, sus_scores

    rows = [[5, 1] * 5, [3] * 10, [4, 2, 4, 2, 4, 2, 4, 2, 4, 2]]
    f = sus_csv(tmp_path / "sus.csv", rows)
    assert main(["study", str(f)]) == 0
    out = capsys.readouterr().out
    import pandas as pd
    scores = pd.read_csv(tmp_path / "sus_scores.csv")
    assert scores["sus"].tolist() == sus_scores(read_csv(f, instrument="sus"))["sus"].tolist() == [100.0, 50.0, 75.0]
    assert {"grade", "adjective"} <= set(scores.columns) and "SUS: 3 answer sets" in out
    assert (tmp_path / "sus.png").read_bytes()[:4] == b"\x89PNG" and (tmp_path / "sus_items.csv").exists()


def test_study_reads_a_tlx_export(tmp_path):
    f = tmp_path / "tlx.csv"
    f.write_text("participant,task,mental,physical,temporal,performance,effort,frustration\n"
                 "a,T1,50,20,30,40,60,10\na,T2,70,30,40,50,80,20\nb,T1,40,10,20,30,50,20\nb,T2,60,20,30,40,70,30\n")
    assert main(["study", str(f), "--out", str(tmp_path / "res")]) == 0
    import pandas as pd
    scores = pd.read_csv(tmp_path / "res" / "tlx_scores.csv")
    assert scores["raw_tlx"].round(3).tolist() == [35.0, 48.333, 28.333, 41.667]
    assert (tmp_path / "res" / "tlx.png").exists()


def test_study_of_a_file_that_is_no_questionnaire_says_so(tmp_path, capsys):
    f = tmp_path / "x.csv"
    f.write_text("name,colour\nann,red\n")
    assert main(["study", str(f)]) == 2
    err = capsys.readouterr().err
    assert "neither as SUS nor as NASA-TLX" in err and "--instrument" in err
