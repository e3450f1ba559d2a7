"""One input of a batch run: a photo of a drawing -> a rigged (and animated) model in files.

:func:`run_job` is the unit of work a batch runs, serially or on a Dask worker: it reads the
photo (and its joint file), calls :func:`creator_nb.animate_drawing` (MagicToon's model
creator and human template, Feng et al., *MagicToon: A 2D-to-3D creative cartoon modeling
system with mobile AR*), writes the formats asked for, each atomically, and last a *sidecar*
``<name>.batch.json`` beside them holding the input's key (a hash of the input files' bytes
and the options), so that ``--resume`` can tell a finished output from one to make again. A
job interrupted at any point leaves no sidecar, hence is made again.

A bad input is not an exception here: :func:`run_job` returns a record whose ``status`` is
``"failed"`` with the error's message and hint. Only unexpected errors (bugs) propagate, so
that the runner can retry them once.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from creator_nb import __version__
from creator_nb.constants import PREVIEW_FPS
from creator_nb.errors import BatchError, CreatorError, ExportError
from creator_nb.io.atomic import write_atomic

__all__ = ["Job", "Options", "blank_record", "FORMATS", "MOTIONS", "STAGES", "SIDECAR", "run_job", "job_key", "finished",
           "options_from"]

#: Output formats: glTF binary (mesh, texture, skin, the clip), animated GIF and MP4 of the clip,
#: and OBJ (the mesh in its rest pose, every region in one file).
FORMATS = ("glb", "gif", "mp4", "obj")
#: Formats that need a clip (``motion``).
ANIMATED = ("gif", "mp4")
#: Built-in motions (besides a .bvh file).
MOTIONS = ("jump", "run", "walk", "wave")
#: The stages a job's time is split into (seconds each in a record's ``stages``).
STAGES = ("segmentation", "modelling", "rigging", "export")
#: Suffix of the file that records a finished output's key.
SIDECAR = ".batch.json"


@dataclass(frozen=True)
class Options:
    """What every input of a run is made into (the same for all; part of each input's key).

    Attributes
    ----------
    formats : tuple of str
        Of :data:`FORMATS`.
    motion : str or None
        A built-in motion (:data:`MOTIONS`) or a .bvh path; None: rigged, no clip.
    method : str
        Segmentation, ``"character"`` or ``"magictoon"`` (:func:`creator_nb.from_drawing`).
    detail : float
        Mesh density (``density`` of :func:`creator_nb.from_drawing`; higher is finer).
    fps : float
        Frames per second of GIF/MP4.
    size : int
        Width and height of GIF/MP4 frames in pixels.
    transparent : bool
        GIF background transparent (else white, as MP4).
    """

    formats: tuple = ("glb",)
    motion: str | None = None
    method: str = "character"
    detail: float = 3.0
    fps: float = PREVIEW_FPS
    size: int = 240
    transparent: bool = True

    def as_dict(self) -> dict:
        d = asdict(self)
        d["formats"] = list(self.formats)
        return d


def options_from(formats=("glb",), motion=None, method="character", detail=3.0, fps=PREVIEW_FPS, size=240,
                 transparent=True) -> Options:
    """Checked :class:`Options`; a :class:`~creator_nb.errors.BatchError` naming the option otherwise."""
    from creator_nb.pipelines.photo.drawing import METHODS

    if isinstance(formats, str):
        formats = [f.strip() for f in formats.split(",") if f.strip()]
    formats = tuple(dict.fromkeys(f.lower().lstrip(".") for f in formats))
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise BatchError(f"unknown output format {', '.join(bad) or '(none)'}.",
                         f"Use one or more of {','.join(FORMATS)}, e.g. --format glb,gif.")
    if motion is not None:
        motion = str(motion)
        if motion not in MOTIONS:
            p = Path(motion)
            if p.suffix.lower() != ".bvh":
                raise BatchError(f"--motion {motion!r} is neither a built-in motion nor a .bvh file.",
                                 f"Use one of {', '.join(MOTIONS)} or a path to a .bvh file.")
            if not p.is_file():
                raise BatchError(f"the motion file {motion} does not exist.", "Check the path of the .bvh file.")
            motion = str(p.resolve())
    need = [f for f in formats if f in ANIMATED]
    if need and motion is None:
        raise BatchError(f"{' and '.join(need)} show a motion, and none was given.",
                         f"Add --motion {'|'.join(MOTIONS)} (or a .bvh file), or drop {','.join(need)}.")
    if method not in METHODS:
        raise BatchError(f"--method {method!r} is not a segmentation method.", f"Use one of {', '.join(METHODS)}.")
    try:
        detail, fps, size = float(detail), float(fps), int(size)
    except (TypeError, ValueError):
        raise BatchError("--detail, --fps and --size must be numbers.", "E.g. --detail 3 --fps 12 --size 240.") \
            from None
    if not (0.1 <= detail <= 50):
        raise BatchError(f"--detail {detail:g} is out of range.", "Use a mesh density from 0.1 to 50 (default 3).")
    if not (1 <= fps <= 60):
        raise BatchError(f"--fps {fps:g} is out of range.", "Use 1 to 60 frames per second.")
    if not (16 <= size <= 2048):
        raise BatchError(f"--size {size} is out of range.", "Use 16 to 2048 pixels.")
    return Options(formats=formats, motion=motion, method=method, detail=detail, fps=fps, size=size,
                   transparent=bool(transparent))


@dataclass(frozen=True)
class Job:
    """One input: the photo, its optional joint file, and where its outputs go.

    Attributes
    ----------
    image : str
        Path of the photo.
    out_dir : str
        Folder of the outputs.
    name : str
        Outputs are ``out_dir/name.<format>`` (``name`` may hold subfolders).
    joints : str or None
        An AnimatedDrawings ``char_cfg.yaml``; None: one beside the photo, else joints found
        from the silhouette (:func:`creator_nb.batch.joints.auto_joints`).
    """

    image: str
    out_dir: str
    name: str
    joints: str | None = None

    def output(self, fmt) -> Path:
        return Path(self.out_dir) / f"{self.name}.{fmt}"

    @property
    def sidecar(self) -> Path:
        return Path(self.out_dir) / f"{self.name}{SIDECAR}"

    def joint_file(self) -> Path | None:
        if self.joints:
            return Path(self.joints)
        beside = Path(self.image).with_name("char_cfg.yaml")
        return beside if beside.is_file() else None


def _sha(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def job_key(job: Job, options: Options) -> str:
    """The hash an output is recorded under: the input files' bytes, the options, the version.

    Raises OSError when a file cannot be read.
    """
    h = hashlib.sha256()
    h.update(_sha(job.image).encode())
    jf = job.joint_file()
    h.update(b"joints:" + (_sha(jf).encode() if jf is not None else b"auto"))
    if options.motion and options.motion not in MOTIONS:
        h.update(b"motion:" + _sha(options.motion).encode())
    h.update(json.dumps(options.as_dict(), sort_keys=True).encode())
    h.update(__version__.encode())
    return h.hexdigest()


def finished(job: Job, options: Options) -> dict | None:
    """The record of a finished output for the same input and options, or None.

    Finished means: the sidecar holds this input's key and every output it lists is there,
    with the size and hash it recorded.
    """
    try:
        side = json.loads(job.sidecar.read_text("utf-8"))
        if side.get("key") != job_key(job, options):
            return None
        for fmt in options.formats:
            info = side["outputs"][fmt]
            p = job.output(fmt)
            if p.stat().st_size != info["bytes"] or _sha(p) != info["sha256"]:
                return None
        return side["record"]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def blank_record(job, **kw) -> dict:
    """A record of ``job`` that has not succeeded (``status="failed"``, zero times); ``kw`` overrides fields."""
    rec = dict(input=job.image, name=job.name, status="failed", seconds=0.0,
               stages={s: 0.0 for s in STAGES}, outputs={}, sizes={}, input_bytes=None, models=0,
               vertices=0, joints="", error="", message="", hint="", warnings=[], attempts=1)
    rec.update(kw)
    return rec


def _merged(models):
    """All regions as one model (their rest meshes), for OBJ."""
    from creator_nb.model.scene import Model

    Vs, Fs, UVs, n = [], [], [], 0
    for m in models:
        Vs.append(np.asarray(m.V, float))
        Fs.append(np.asarray(m.F) + n)
        n += len(m.V)
    out = Model(name="drawing")
    out.set_geometry(np.vstack(Vs), np.vstack(Fs), None)
    return out


def _export(job, options, scene):
    """Write every format atomically; returns {fmt: bytes}."""
    from creator_nb.io.gltf import export_glb, export_mesh

    sizes, frames = {}, None
    for fmt in options.formats:
        path = job.output(fmt)
        if fmt == "glb":
            export_glb(scene, path)
        elif fmt == "obj":
            export_mesh(_merged(scene.models), path, posed=False)
        else:
            from creator_nb.io.video import write_video
            from creator_nb.pipelines.animate.preview import clip_frames

            if frames is None:   # rendered once, on a transparent background, for GIF and MP4
                frames = np.stack(clip_frames(scene, scene.clips[0], fps=options.fps, width=options.size,
                                              height=options.size, background=None))
            write_video(path, frames, options.fps, transparent=(fmt == "gif" and options.transparent))
        sizes[fmt] = path.stat().st_size
    return sizes


def _auto(result):
    """The nine joints (input pixels) measured on the silhouette at the working resolution (the
    cost does not grow with the photo)."""
    from creator_nb.batch.joints import auto_joints
    from creator_nb.pipelines.photo.drawing import working_foreground

    return {k: np.asarray(p, float) / result.image.scale for k, p in auto_joints(working_foreground(result)).items()}


def run_job(job: Job, options: Options, key: str | None = None) -> dict:
    """Make one input's outputs; the record of how it went.

    Parameters
    ----------
    job : Job
    options : Options
    key : str, optional
        :func:`job_key` if already computed.

    Returns
    -------
    dict
        ``input, name, status ("done" | "failed"), seconds, stages {segmentation, modelling,
        rigging, export}, outputs {fmt: path}, sizes {fmt: bytes}, input_bytes, models,
        vertices, joints ("file" | "auto"), error, message, hint, warnings, attempts``.
        A bad input gives ``status="failed"`` with the :class:`~creator_nb.errors.CreatorError`'s
        class name, message and hint; nothing is written for it, and an older output at
        the same place loses its sidecar (it is not this input's any more).
    """
    from creator_nb.pipelines.animate.animate_drawing import animate_drawing

    t0 = time.perf_counter()
    marks = {}
    rec = blank_record(job)
    try:
        try:
            rec["input_bytes"] = os.path.getsize(job.image)
            key = key or job_key(job, options)
        except OSError as exc:
            raise BatchError(f"cannot read {job.image}: {exc.strerror or exc}.",
                             "Check that the file exists and that you may read it.") from None
        jf = job.joint_file()
        rec["joints"] = "file" if jf is not None else "auto"

        def progress(_f, step):
            marks.setdefault(step.split()[0], time.perf_counter())

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            scene = animate_drawing(job.image, options.motion or "jump", joints=str(jf) if jf else _auto,
                                    progress=progress, method=options.method, density=options.detail)
        rec["warnings"] = sorted({str(w.message) for w in caught})
        if options.motion is None:
            scene.clips = []
        t_model = marks.get("skeleton", t0)
        seg_s = float(scene.drawing.timings.get("segmentation", 0.0) + scene.drawing.timings.get("load", 0.0)) / 1e3
        rec["stages"]["segmentation"] = seg_s
        rec["stages"]["modelling"] = max(t_model - t0 - seg_s, 0.0)
        rec["stages"]["rigging"] = time.perf_counter() - t_model
        rec["models"] = len(scene.models)
        rec["vertices"] = int(sum(len(m.V) for m in scene.models))
        job.sidecar.unlink(missing_ok=True)            # the outputs are about to change
        t_exp = time.perf_counter()
        sizes = _export(job, options, scene)
        rec["stages"]["export"] = time.perf_counter() - t_exp
        rec["status"] = "done"
        rec["sizes"] = sizes
        rec["outputs"] = {f: str(job.output(f)) for f in options.formats}
    except CreatorError as exc:
        rec.update(error=type(exc).__name__, message=exc.message, hint=exc.hint)
        try:
            job.sidecar.unlink(missing_ok=True)
        except OSError:
            pass
    rec["seconds"] = time.perf_counter() - t0
    if rec["status"] == "done":
        side = dict(key=key, options=options.as_dict(), input=job.image,
                    outputs={f: dict(file=job.output(f).name, bytes=rec["sizes"][f], sha256=_sha(job.output(f)))
                             for f in options.formats}, record=rec)
        write_atomic(job.sidecar, json.dumps(side, indent=1, sort_keys=True), ExportError)
    return rec
