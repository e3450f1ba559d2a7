"""The inputs of a batch run: a folder, a glob, or a CSV listing photos (and joint files).

Each input becomes a :class:`~creator_nb.batch.job.Job` whose outputs are named after the
photo's path relative to the folder (or the glob's fixed part, or the CSV's folder), so
``a/cat.png`` and ``b/cat.png`` go to ``OUT/a/cat.*`` and ``OUT/b/cat.*``. Two inputs whose
outputs would still be the same files (``cat.png`` and ``cat.jpg``) are refused before
anything runs.
"""
from __future__ import annotations

import csv
import glob as _glob
import os
from pathlib import Path

from creator_nb.batch.job import Job
from creator_nb.errors import BatchError

__all__ = ["IMAGE_SUFFIXES", "find_inputs", "check_collisions", "check_writable", "CSV_COLUMNS"]

#: Photo suffixes a folder or a glob is searched for (case-insensitive).
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".tif", ".tiff", ".webp")
#: Columns of an input CSV: ``image`` (required), ``joints`` (a char_cfg.yaml) and ``name``
#: (the outputs' name) optional; paths relative to the CSV's folder.
CSV_COLUMNS = ("image", "joints", "name")


def _is_image(p: Path) -> bool:
    return p.suffix.lower() in IMAGE_SUFFIXES and not p.name.startswith(".")


def _name(path: Path, root: Path) -> str:
    try:
        rel = path.resolve().relative_to(root.resolve())
    except ValueError:
        rel = Path(path.name)
    return rel.with_suffix("").as_posix()


def _from_csv(path: Path, out_dir: str) -> list[Job]:
    from creator_nb.io.text import read_text

    base = path.parent
    text = read_text(path, "input list", BatchError)
    rows = list(csv.DictReader(text.splitlines()))
    if not rows or "image" not in (rows[0].keys() if rows else ()):
        raise BatchError(f"{path} has no 'image' column (columns: {', '.join(rows[0]) if rows else 'none'}).",
                         "Give a CSV with a header line 'image,joints,name' (joints and name optional), "
                         "one photo per line.")
    jobs = []
    for i, row in enumerate(rows, start=2):
        img = (row.get("image") or "").strip()
        if not img:
            raise BatchError(f"{path}, line {i}: the image column is empty.", "Give a photo's path on every line.")
        ip = Path(img) if Path(img).is_absolute() else base / img
        jp = (row.get("joints") or "").strip() or None
        if jp is not None:
            jp = Path(jp) if Path(jp).is_absolute() else base / jp
            if not jp.is_file():
                raise BatchError(f"{path}, line {i}: the joint file {jp} does not exist.",
                                 "Fix the joints column, or leave it empty to find the joints from the drawing.")
            jp = str(jp)
        name = (row.get("name") or "").strip() or _name(ip, base)
        jobs.append(Job(image=str(ip), out_dir=out_dir, name=name, joints=jp))
    return jobs


def find_inputs(source, out_dir) -> list[Job]:
    """The jobs of a run, in a fixed order (sorted paths, or the CSV's order).

    Parameters
    ----------
    source : str or os.PathLike or list
        A folder (searched recursively for :data:`IMAGE_SUFFIXES`), a glob pattern
        (``"photos/*.jpg"``), a ``.csv`` file (:data:`CSV_COLUMNS`), one photo, or a list of
        these.
    out_dir : str or os.PathLike

    Returns
    -------
    list of Job

    Raises
    ------
    BatchError
        Nothing found, a path that does not exist, a bad CSV, or outputs that would collide.
    """
    out_dir = str(out_dir)
    sources = list(source) if isinstance(source, (list, tuple)) else [source]
    jobs = []
    for src in sources:
        s = str(src)
        p = Path(s)
        if p.is_dir():
            found = sorted(q for q in p.rglob("*") if q.is_file() and _is_image(q)
                           and not _inside(q, out_dir))
            if not found:
                raise BatchError(f"the folder {p} holds no photos ({', '.join(IMAGE_SUFFIXES)}).",
                                 "Put the photos of the drawings in it, or give a glob such as 'photos/*.jpg'.")
            jobs += [Job(image=str(q), out_dir=out_dir, name=_name(q, p)) for q in found]
        elif p.suffix.lower() == ".csv" and p.is_file():
            jobs += _from_csv(p, out_dir)
        elif p.is_file():
            jobs.append(Job(image=str(p), out_dir=out_dir, name=p.stem))
        elif _glob.has_magic(s):
            found = sorted(Path(q) for q in _glob.glob(s, recursive=True) if Path(q).is_file())
            if not found:
                raise BatchError(f"no file matches {s!r}.", "Check the pattern (quote it so the shell leaves it).")
            root = Path(os.path.commonpath([str(q.parent.resolve()) for q in found]))
            jobs += [Job(image=str(q), out_dir=out_dir, name=_name(q, root)) for q in found]
        else:
            raise BatchError(f"{s} does not exist.", "Give a folder of photos, a glob, a .csv list or a photo.")
    if not jobs:
        raise BatchError("there is nothing to convert.", "Give a folder of photos, a glob or a .csv list.")
    check_collisions(jobs)
    return jobs


def _inside(q: Path, out_dir: str) -> bool:
    try:
        q.resolve().relative_to(Path(out_dir).resolve())
        return True
    except ValueError:
        return False


def check_collisions(jobs) -> None:
    """Refuse inputs whose outputs would be the same files (on a case-insensitive disk too)."""
    seen, clashes = {}, []
    for j in jobs:
        k = (os.path.normcase(os.path.abspath(j.out_dir)), j.name.lower())
        if k in seen and seen[k] != j.image:
            clashes.append((seen[k], j.image, j.name))
        seen.setdefault(k, j.image)
    if clashes:
        lines = "; ".join(f"{a} and {b} would both be {n}.*" for a, b, n in clashes[:5])
        more = f" (and {len(clashes) - 5} more)" if len(clashes) > 5 else ""
        raise BatchError(f"{len(clashes)} pair(s) of inputs would write the same outputs: {lines}{more}.",
                         "Rename one of each pair, or list them in a CSV with a 'name' column for their outputs.")


def check_writable(out_dir) -> Path:
    """Create the output folder if needed and check that a file can be written in it."""
    import tempfile

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=out, prefix=".tmp-check-")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise BatchError(f"cannot write in the output folder {out}: {exc.strerror or exc}.",
                         "Choose a folder you may write in (or create it), e.g. a new folder in your home.") \
            from None
    return out
