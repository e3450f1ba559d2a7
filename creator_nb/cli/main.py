"""``creator-nb``: the toolkit without writing code.

Subcommands: ``convert`` (photos of drawings -> rigged, animated models in files, serially or
on Dask), ``app`` (JupyterLab, or Voila, on the app notebook) and ``study`` (score and plot a
SUS or NASA-TLX export). ``creator-nb COMMAND --help`` says what every option does.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

from creator_nb.constants import PREVIEW_FPS
from creator_nb.errors import CreatorError

__all__ = ["main", "build_parser", "app_notebook", "app_command"]

_EPILOG = """\
examples:
  creator-nb convert drawings/ out/                       rigged models (GLB), joints found from each drawing
  creator-nb convert drawings/ out/ --motion jump --format glb,gif,mp4
  creator-nb convert "scans/**/*.jpg" out/ --motion walk.bvh --workers 2
  creator-nb convert list.csv out/ --resume               CSV columns: image[,joints][,name]
  creator-nb app                                          JupyterLab on the app notebook
  creator-nb study sus_export.csv                         SUS scores, grades and a figure

Run 'creator-nb COMMAND --help' for each command's options.
"""

_CONVERT_HELP = """\
Turn every photo of a drawing into a rigged 3-D model (MagicToon's model creator and human
template), and with --motion into an animation, written as GLB, GIF, MP4 and/or OBJ files.

DRAWINGS is a folder (searched recursively for .png .jpg .jpeg .bmp .gif .tif .tiff .webp),
a glob pattern (quote it: "photos/*.jpg"; ** for subfolders), a single photo, or a .csv list
with a header line and the columns image (required), joints (an AnimatedDrawings
char_cfg.yaml, optional) and name (the outputs' name, optional); paths in the CSV are
relative to the CSV's folder. Several DRAWINGS may be given.

The joints of each drawing come from, in order: the CSV's joints column, a char_cfg.yaml
beside the photo, or else they are placed from the drawing's silhouette (a standing figure
facing you; elbows and knees on the limbs' medial axis).

Outputs go to OUT/<name>.<format>, <name> being the photo's path inside DRAWINGS without its
suffix (a/cat.png -> OUT/a/cat.glb). Each output is written atomically (a temporary file
renamed when complete), so an interrupted run leaves no half file. Beside the outputs,
<name>.batch.json records a hash of the input's bytes (photo, joint file, BVH) and the
options: --resume skips inputs whose outputs are there for the same hash.

One bad photo never stops the run: OUT/summary.csv and OUT/summary.json list every input
with its result (done, skipped, failed), time per stage (segmentation, modelling, rigging,
export), file sizes, and for a failure the error's message and what to do. A progress bar
shows the files done, failed and left.

Exit status: 0 when every input is done or skipped, 1 when some failed, 2 when the run
could not start (no photos, an output folder that cannot be written, outputs that would
collide, a scheduler that does not answer, a bad option).
"""

_CONVERT_EPILOG = """\
examples:
  creator-nb convert drawings/ out/
      one GLB per photo: textured mesh, skeleton and skin weights (no clip)
  creator-nb convert drawings/ out/ --motion wave --format glb,gif --fps 12 --size 320
      a waving clip in the GLB, and a 320x320 GIF of it with a transparent background
  creator-nb convert class.csv out/ --motion mocap/run.bvh --format glb,mp4
      retarget a BVH (CMU, Mixamo/Rokoko or AnimatedDrawings joint names) onto each drawing
  creator-nb convert drawings/ out/ --workers 2 --memory-limit 3GB
      two worker processes on this machine (Dask); the same files as a serial run
  creator-nb convert drawings/ out/ --scheduler tcp://10.0.0.5:8786
      on a running Dask cluster (its workers need creator_nb and must see both folders)
  creator-nb convert drawings/ out/ --resume
      after an interruption: only what is missing or changed is made again
"""

_APP_HELP = """\
Open the app (draw, make 3D, rig, animate, place in a photo, export) in JupyterLab, like
'make app': the packaged app notebook is copied into --dir (the current folder by default;
an existing copy is kept, with your changes) and JupyterLab opens on it. With --voila, the
classroom app (no code, no printed output) is served by Voila instead.
"""

_APP_EPILOG = """\
examples:
  creator-nb app                     JupyterLab on ./app.ipynb at http://127.0.0.1:8888
  creator-nb app --port 9999 --dir ~/creator
  creator-nb app --voila             the classroom app for children, in Voila
  creator-nb app --print-command     show what would run, and run nothing
"""

_STUDY_HELP = """\
Score a usability questionnaire export and plot it (creator_nb.study): SUS (System Usability
Scale, 10 items, 1-5) or NASA-TLX (six ratings, optionally the 15 pairwise weights). Any
export creator_nb.study.read_csv reads: item texts or Q1..Q10 headers, answer labels or
codes, wide or long layout, ';' or tab separators, Qualtrics' extra header rows.

Writes beside FILE (or into --out): <stem>_scores.csv (one score per participant, per task
where there are tasks; SUS with grade and adjective), <stem>_items.csv (mean, SD and 95 %
interval of each item), and <stem>.png (mean SUS items, or TLX ratings per task). Prints
the scores and their mean.
"""

_STUDY_EPILOG = """\
examples:
  creator-nb study sus.csv                       SUS (found from the headers)
  creator-nb study tlx.csv --instrument tlx --weighted --out results/
  creator-nb study tlx.csv --instrument tlx --reverse-performance
"""


def build_parser() -> argparse.ArgumentParser:
    """The ``creator-nb`` argument parser (every subcommand and option)."""
    from creator_nb import __version__
    from creator_nb.batch.job import FORMATS, MOTIONS
    from creator_nb.batch.runner import CONNECT_TIMEOUT

    raw = argparse.RawDescriptionHelpFormatter
    p = argparse.ArgumentParser(
        prog="creator-nb", formatter_class=raw, epilog=_EPILOG,
        description="creator_nb from the command line: convert photos of drawings into rigged, animated "
                    "3-D models in bulk; open the app; score a usability study.")
    p.add_argument("--version", action="version", version=f"creator-nb {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)

    c = sub.add_parser("convert", help="photos of drawings -> rigged, animated models (GLB, GIF, MP4, OBJ)",
                       description=_CONVERT_HELP, epilog=_CONVERT_EPILOG, formatter_class=raw)
    c.add_argument("drawings", nargs="+", metavar="DRAWINGS",
                   help="a folder of photos, a quoted glob, a photo, or a .csv list (image[,joints][,name])")
    c.add_argument("out", metavar="OUT", help="the output folder (created if missing)")
    what = c.add_argument_group("what to make")
    what.add_argument("-f", "--format", default="glb", metavar="LIST",
                      help=f"comma-separated output formats among {','.join(FORMATS)} (default: glb). "
                           "glb: mesh, texture, skeleton, skin weights and the clip (glTF 2.0); gif/mp4: the "
                           "clip rendered (needs --motion); obj: the mesh in its rest pose, all regions in one file")
    what.add_argument("-m", "--motion", default=None, metavar="NAME|FILE.bvh",
                      help=f"animate with a built-in motion ({', '.join(MOTIONS)}) or a BVH file, retargeted "
                           "onto each drawing's skeleton (default: none, the model is rigged only)")
    what.add_argument("--method", default="character", choices=("character", "magictoon"),
                      help="segmentation: 'character' (default) models the whole character, open strokes such "
                           "as stick limbs included; 'magictoon' is the paper's pipeline (closed regions only)")
    what.add_argument("--detail", type=float, default=3.0, metavar="D",
                      help="mesh density, as from_drawing's density (default 3; 1 is coarse, 10 fine; "
                           "the cost grows with it)")
    what.add_argument("--fps", type=float, default=PREVIEW_FPS, metavar="N",
                      help=f"frames per second of GIF and MP4 (default {PREVIEW_FPS:g})")
    what.add_argument("--size", type=int, default=240, metavar="PX",
                      help="width and height of GIF and MP4 frames in pixels (default 240)")
    what.add_argument("--opaque", action="store_true",
                      help="GIF on a white background (default: transparent; MP4 is always on white)")
    run = c.add_argument_group("how to run")
    run.add_argument("--resume", action="store_true",
                     help="skip inputs whose outputs are already in OUT for the same input bytes and options")
    run.add_argument("-j", "--workers", type=int, default=0, metavar="N",
                     help="run on N worker processes of this machine (a local Dask cluster, one thread each); "
                          "default 0: one file after the other in this process")
    run.add_argument("--scheduler", default=None, metavar="tcp://HOST:8786",
                     help="run on an existing Dask cluster: the scheduler's address (an error after "
                          f"{CONNECT_TIMEOUT:g} s if it does not answer)")
    run.add_argument("--memory-limit", default="auto", metavar="SIZE",
                     help="memory limit of each local worker, e.g. 2GB (default auto: the machine's memory "
                          "shared between them); a worker over it is restarted and its file run again on another")
    run.add_argument("-q", "--quiet", action="store_true", help="no progress bar and no table at the end")

    a = sub.add_parser("app", help="open the app in JupyterLab (or the classroom app in Voila)",
                       description=_APP_HELP, epilog=_APP_EPILOG, formatter_class=raw)
    a.add_argument("--port", type=int, default=8888, help="port to serve on (default 8888)")
    a.add_argument("--ip", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    a.add_argument("--dir", default=".", metavar="FOLDER",
                   help="folder the notebook is copied to and saved scenes go (default: the current folder)")
    a.add_argument("--voila", action="store_true", help="serve the classroom app with Voila instead of JupyterLab")
    a.add_argument("--no-browser", action="store_true", help="do not open a browser window")
    a.add_argument("--print-command", action="store_true", help="print the command that would run, and exit")

    s = sub.add_parser("study", help="score and plot a SUS or NASA-TLX questionnaire export (CSV)",
                       description=_STUDY_HELP, epilog=_STUDY_EPILOG, formatter_class=raw)
    s.add_argument("file", metavar="FILE.csv", help="the questionnaire export")
    s.add_argument("-i", "--instrument", choices=("auto", "sus", "tlx"), default="auto",
                   help="which questionnaire FILE holds (default auto: SUS if its headers read as SUS, else TLX)")
    s.add_argument("--weighted", action="store_true",
                   help="TLX: weighted workload from the 15 pairwise comparisons in FILE (default: raw TLX)")
    s.add_argument("--reverse-performance", action="store_true",
                   help="TLX: the performance item was asked as 'how well did you do' (high = good)")
    s.add_argument("-o", "--out", default=None, metavar="FOLDER", help="where to write (default: beside FILE)")
    s.add_argument("--no-plot", action="store_true", help="write the tables only")
    return p


# ---------------------------------------------------------------- convert
def _convert(args) -> int:
    from creator_nb.batch.inputs import check_writable, find_inputs
    from creator_nb.batch.job import options_from
    from creator_nb.batch.runner import run_batch

    options = options_from(args.format, motion=args.motion, method=args.method, detail=args.detail,
                           fps=args.fps, size=args.size, transparent=not args.opaque)
    check_writable(args.out)
    jobs = find_inputs(args.drawings, args.out)
    if args.workers < 0:
        from creator_nb.errors import BatchError
        raise BatchError(f"--workers {args.workers} is not a number of workers.", "Use --workers 0 or more.")
    summary = run_batch(jobs, options, args.out, resume=args.resume, workers=args.workers,
                        scheduler=args.scheduler, memory_limit=args.memory_limit, progress=not args.quiet)
    if not args.quiet:
        _print_table(summary)
    return 1 if summary.failed else 0


def _print_table(summary):
    rows = [(r["name"], r["status"], f"{r['seconds']:.1f}", str(sum(r.get("sizes", {}).values()) or ""),
             (r["message"] + (" " + r["hint"] if r["hint"] else "")) if r["status"] == "failed" else "")
            for r in summary.records]
    heads = ("input", "result", "seconds", "bytes", "why")
    w = [max([len(h)] + [len(r[i]) for r in rows]) for i, h in enumerate(heads[:4])]
    print("  ".join(h.ljust(w[i]) for i, h in enumerate(heads[:4])) + "  " + heads[4])
    for r in rows:
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r[:4])) + "  " + r[4])
    print(f"{summary.count('done')} done, {summary.count('skipped')} skipped, {summary.count('failed')} failed "
          f"in {summary.seconds:.1f} s on {summary.workers} worker(s). Summary: {summary.csv_path} and "
          f"{summary.json_path}")


# ---------------------------------------------------------------- app
def _notebook_source(name: str) -> Path:
    """The packaged notebook ``name`` (in the wheel: creator_nb/notebooks/; in a checkout: notebooks/)."""
    here = Path(__file__).resolve().parents[1]
    for cand in (here / "notebooks" / name, here.parent / "notebooks" / name):
        if cand.is_file():
            return cand
    raise CreatorError(f"the app notebook {name} is not in this installation.",
                       "Reinstall creator_nb (pip install creator_nb[app]), or run from its source folder.")


def app_notebook(folder=".", voila=False) -> Path:
    """The app notebook in ``folder``: copied there from the package if it is not there yet."""
    name = "classroom.ipynb" if voila else "app.ipynb"
    src = _notebook_source(name)
    dst = Path(folder).expanduser() / name
    if not dst.exists():
        try:
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
        except OSError as exc:
            raise CreatorError(f"cannot copy the app notebook into {dst.parent}: {exc.strerror or exc}.",
                               "Give a folder you may write in with --dir.") from None
    return dst


def app_command(args) -> list:
    """The command ``creator-nb app`` runs (JupyterLab or Voila on the notebook)."""
    nb = app_notebook(args.dir, voila=args.voila)
    if args.voila:
        cmd = [sys.executable, "-m", "voila", str(nb), f"--port={args.port}", f"--Voila.ip={args.ip}"]
        if args.no_browser:
            cmd.append("--no-browser")
        return cmd
    cmd = [sys.executable, "-m", "jupyter", "lab", str(nb), f"--port={args.port}", f"--ip={args.ip}",
           f"--ServerApp.root_dir={nb.parent}"]
    if args.no_browser:
        cmd.append("--no-browser")
    if hasattr(os, "getuid") and os.getuid() == 0:
        cmd.append("--allow-root")
    return cmd


def _app(args) -> int:
    import importlib.util

    cmd = app_command(args)
    if args.print_command:
        print(" ".join(cmd))
        return 0
    mod = "voila" if args.voila else "jupyterlab"
    if importlib.util.find_spec(mod) is None:
        raise CreatorError(f"{'Voila' if args.voila else 'JupyterLab'} is not installed.",
                           "pip install 'creator_nb[app]'")
    return subprocess.call(cmd)


# ---------------------------------------------------------------- study
def _read_study(path, instrument):
    from creator_nb.errors import StudyDataError
    from creator_nb.study import read_csv

    if instrument != "auto":
        return instrument, read_csv(path, instrument=instrument)
    errors = []
    for inst in ("sus", "tlx"):
        try:
            return inst, read_csv(path, instrument=inst)
        except StudyDataError as exc:
            errors.append(f"as {inst.upper()}: {exc.message}")
    raise StudyDataError(f"{path} reads neither as SUS nor as NASA-TLX ({'; '.join(errors)}).",
                         "Give --instrument sus or tlx to see that questionnaire's own message.")


def _study(args) -> int:
    import pandas as pd

    from creator_nb.io.atomic import write_atomic
    from creator_nb.study import scoring, stats
    from creator_nb.study.io import item_columns

    path = Path(args.file)
    inst, df = _read_study(path, args.instrument)
    out = Path(args.out) if args.out else path.parent
    by = "task" if "task" in df.columns and df["task"].nunique() > 1 else None
    if inst == "sus":
        scores = scoring.sus_scores(df)
        scores["grade"] = scoring.sus_grade(scores["sus"])
        scores["adjective"] = scoring.sus_adjective(scores["sus"])
        value = "sus"
    else:
        scores = scoring.tlx_scores(df, weighted=args.weighted, reverse_performance=args.reverse_performance)
        value = "weighted_tlx" if args.weighted else "raw_tlx"
        value = value if value in scores.columns else [c for c in scores.columns if "tlx" in c][0]
    cols, name = list(item_columns(inst)), ("item" if inst == "sus" else "dimension")
    items = stats.describe_items(df, cols, by=by, name=name)
    desc = stats.describe(scores, value, by=by)
    files = [write_atomic(out / f"{path.stem}_scores.csv", scores.to_csv(index=False), CreatorError),
             write_atomic(out / f"{path.stem}_items.csv", items.to_csv(index=False), CreatorError)]
    if not args.no_plot:
        import matplotlib
        matplotlib.use("Agg")
        import io

        from creator_nb.study import plots
        if inst == "sus":   # the items over every task
            ax = plots.plot_sus_items(items if by is None else stats.describe_items(df, cols, name="item"))
        else:
            ax = plots.plot_tlx_means(items if by is not None else items.assign(task="all"))
        buf = io.BytesIO()
        ax.figure.savefig(buf, format="png", dpi=120, bbox_inches="tight")
        files.append(write_atomic(out / f"{path.stem}.png", buf.getvalue(), CreatorError))
    with pd.option_context("display.width", 120, "display.max_rows", 60):
        print(f"{'SUS' if inst == 'sus' else 'NASA-TLX'}: {len(scores)} answer sets from {path}")
        print(scores.to_string(index=False))
        print(desc.to_string(index=False))
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


def main(argv=None) -> int:
    """Run ``creator-nb`` with ``argv`` (default ``sys.argv[1:]``); the exit status.

    A :class:`~creator_nb.errors.CreatorError` (bad input, an option that does not fit, a run
    that cannot start) is printed as its message and hint, with status 2.
    """
    args = build_parser().parse_args(argv)
    try:
        return {"convert": _convert, "app": _app, "study": _study}[args.command](args)
    except CreatorError as exc:
        print(f"creator-nb {args.command}: error: {exc.message}", file=sys.stderr)
        if exc.hint:
            print(f"  {exc.hint}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("creator-nb: interrupted (finished files are kept; --resume goes on from there).", file=sys.stderr)
        return 130


if __name__ == "__main__":   # pragma: no cover
    sys.exit(main())
