"""One job: options, the key and sidecar that --resume reads, and bad photos as failed records."""
from __future__ import annotations

import json

import pytest

from creator_nb.batch.job import FORMATS, SIDECAR, Job, finished, job_key, options_from, run_job
from creator_nb.errors import BatchError
from creator_nb.io.gltf import read_glb

from .conftest import blank_page


@pytest.mark.parametrize("kw, match", [
    (dict(formats="glb,fbx"), "unknown output format fbx"),
    (dict(formats=""), "unknown output format"),
    (dict(formats="glb,gif"), "show a motion"),
    (dict(formats="mp4", motion="dance"), "neither a built-in motion"),
    (dict(motion="missing.bvh"), "does not exist"),
    (dict(method="deep"), "not a segmentation method"),
    (dict(detail=0), "out of range"),
    (dict(detail="fine"), "must be numbers"),
    (dict(fps=500, motion="jump", formats="gif"), "out of range"),
    (dict(size=4), "out of range"),
])
def test_bad_options_are_refused_with_a_hint(kw, match):
    with pytest.raises(BatchError, match=match) as e:
        options_from(**kw)
    assert e.value.hint


def test_options_keep_their_order_once_each():
    o = options_from("GIF, glb,.gif,obj", motion="wave")
    assert o.formats == ("gif", "glb", "obj") and set(o.formats) <= set(FORMATS)


@pytest.fixture
def made(drawings, tmp_path):
    """A finished job (GLB and OBJ with a jump) and its options."""
    job = Job(image=str(sorted(drawings.iterdir())[0]), out_dir=str(tmp_path / "out"), name="fig")
    options = options_from("glb,obj", motion="jump")
    rec = run_job(job, options)
    return job, options, rec


def test_a_drawing_becomes_its_files_and_a_sidecar(made):
    job, options, rec = made
    assert rec["status"] == "done" and rec["error"] == "" and rec["joints"] == "auto"
    assert rec["models"] >= 1 and rec["vertices"] > 0
    assert set(rec["stages"]) == {"segmentation", "modelling", "rigging", "export"}
    for fmt in ("glb", "obj"):
        assert job.output(fmt).stat().st_size == rec["sizes"][fmt] > 0
    doc = read_glb(job.output("glb"))
    assert doc["gltf"].skins and [a.name for a in doc["gltf"].animations] == ["jump"]
    side = json.loads(job.sidecar.read_text())
    assert side["key"] == job_key(job, options) and side["record"]["status"] == "done"
    assert finished(job, options)["sizes"] == rec["sizes"]


def test_no_motion_means_a_rigged_model_without_a_clip(drawings, tmp_path):
    job = Job(image=str(sorted(drawings.iterdir())[0]), out_dir=str(tmp_path / "out"), name="still")
    rec = run_job(job, options_from("glb"))
    doc = read_glb(job.output("glb"))
    assert rec["status"] == "done" and doc["gltf"].skins and not doc["gltf"].animations


def test_the_key_changes_with_the_photo_the_joints_and_the_options(made, tmp_path):
    job, options, _ = made
    key = job_key(job, options)
    assert finished(job, options_from("glb,obj", motion="wave")) is None
    assert finished(job, options_from("glb,obj", motion="jump", detail=4)) is None
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("skeleton: []\n")
    assert job_key(Job(job.image, job.out_dir, job.name, joints=str(cfg)), options) != key
    data = open(job.image, "rb").read()
    open(job.image, "wb").write(data[:-1] + bytes([data[-1] ^ 1]))
    assert job_key(job, options) != key and finished(job, options) is None


def test_an_output_changed_since_is_not_finished(made):
    job, options, _ = made
    p = job.output("obj")
    p.write_bytes(p.read_bytes()[:-10])
    assert finished(job, options) is None
    job.output("obj").unlink()
    assert finished(job, options) is None


@pytest.mark.parametrize("content, error, words", [
    (blank_page(), "SegmentationError", "blank"),
    (b"\x89PNG\r\n\x1a\n this is not a picture", "ImageError", ""),
    (None, "BatchError", "cannot read"),
])
def test_a_bad_photo_is_a_failed_record_and_leaves_nothing(tmp_path, content, error, words):
    src = tmp_path / "in" / "bad.png"
    src.parent.mkdir()
    if content is not None:
        src.write_bytes(content)
    job = Job(image=str(src), out_dir=str(tmp_path / "out"), name="bad")
    rec = run_job(job, options_from("glb,gif", motion="jump"))
    assert rec["status"] == "failed" and rec["error"] == error, rec
    assert words.lower() in (rec["message"] + rec["hint"]).lower() and rec["message"] and rec["hint"]
    out = tmp_path / "out"
    assert not out.exists() or list(out.iterdir()) == []


def test_a_failure_takes_an_older_sidecar_away(made, tmp_path):
    job, options, _ = made
    open(job.image, "wb").write(blank_page())
    rec = run_job(job, options)
    assert rec["status"] == "failed" and not job.sidecar.exists()
    assert not (tmp_path / "out" / f"fig{SIDECAR}").exists()
