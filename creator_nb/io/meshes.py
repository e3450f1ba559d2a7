"""Importing triangle meshes (OBJ, PLY, STL, OFF, GLB/GLTF) into the scene, with a report and opt-in repairs.

ANIMA (Lean and Setiadi, "ANIMA - AI-Driven Natural Interpolation for Mesh
ARAP-ing", Sec. 2.3.2) loads meshes with Assimp; here trimesh reads them with
``process=False`` (and ``maintain_order`` for OBJ) so the vertex order is the
file's: vertex ``i`` of the model is vertex ``i`` of the file, and handle
indices chosen elsewhere stay valid.

The stored coordinates are never changed. A model far from the origin or of an
odd size is shown fitted to the view through a similarity transform kept in
``model.meta[VIEW_KEY]`` (see :func:`view_transform`).

Nothing is repaired silently: :func:`load_mesh` reports (``model.meta['mesh_report']``)
and :func:`repair_mesh` repairs only what it is asked to, returning a new model.
"""
from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from creator_nb.constants import SAME_POINT
from creator_nb.algorithms.mesh import repair as mesh_repair
from creator_nb.algorithms.mesh.check import MeshReport, check_mesh
from creator_nb.errors import MeshFileError
from creator_nb.model.scene import Model

__all__ = ["load_mesh", "repair_mesh", "mesh_report", "view_transform", "MESH_FORMATS", "VIEW_KEY",
           "VIEW_HEIGHT", "neutral_texture"]

#: File types read (trimesh names).
MESH_FORMATS = ("obj", "ply", "stl", "off", "glb", "gltf")
#: ``model.meta`` key of the view transform ``{"scale": s, "offset": [x, y, z]}``: shown = V * s + offset.
VIEW_KEY = "view_transform"
#: Height (world units) an imported model is fitted to in the view (models are about 2 units tall).
VIEW_HEIGHT = 2.0
#: Neutral clay colour of models whose file has no texture.
NEUTRAL_RGBA = (205, 200, 190, 255)


def neutral_texture() -> np.ndarray:
    """A 4x4 RGBA texture of one neutral colour, ``(4, 4, 4) uint8``."""
    return np.tile(np.asarray(NEUTRAL_RGBA, np.uint8), (4, 4, 1))


def view_transform(model_or_V) -> tuple[float, np.ndarray]:
    """The similarity ``shown = V * scale + offset`` that shows a model in the view.

    Parameters
    ----------
    model_or_V : Model or (n, 3) array
        A model (its stored ``meta[VIEW_KEY]`` is returned when present) or vertices
        (the transform centring their bounding box and making it ``VIEW_HEIGHT`` tall
        along its largest side).

    Returns
    -------
    scale : float
    offset : (3,) float64
    """
    if isinstance(model_or_V, Model):
        vt = model_or_V.meta.get(VIEW_KEY)
        if vt:
            return float(vt["scale"]), np.asarray(vt["offset"], dtype=np.float64)
        return 1.0, np.zeros(3)
    V = np.asarray(model_or_V, dtype=np.float64)
    lo, hi = V.min(axis=0), V.max(axis=0)
    size = float((hi - lo).max())
    scale = VIEW_HEIGHT / size if size > 0 else 1.0
    return scale, -0.5 * (lo + hi) * scale


def _read(source, file_type):
    """trimesh geometry from a path, bytes or a FileUpload value, and a name."""
    import trimesh
    name = "mesh"
    if isinstance(source, (bytes, bytearray, memoryview)):
        if not file_type:
            raise MeshFileError("Mesh bytes were given without their file type.",
                                f"Pass file_type= one of {', '.join(MESH_FORMATS)}.")
        data = bytes(source)
    elif isinstance(source, dict) or hasattr(source, "content"):   # an ipywidgets FileUpload item
        item = source
        fname = item["name"] if isinstance(item, dict) else item.name
        data = bytes(item["content"] if isinstance(item, dict) else item.content)
        name = Path(fname).stem
        file_type = file_type or Path(fname).suffix.lstrip(".")
    else:
        path = Path(os.fspath(source)).expanduser()
        name = path.stem
        file_type = file_type or path.suffix.lstrip(".")
        if not path.is_file():
            raise MeshFileError(f"There is no file {path}.", "Check the name and the folder.")
        data = path.read_bytes()
        source = path
    file_type = (file_type or "").lower()
    if file_type not in MESH_FORMATS:
        raise MeshFileError(f"{name!r} is not a mesh file creator_nb reads (type {file_type!r}).",
                            f"Use one of {', '.join('.' + f for f in MESH_FORMATS)}.")
    if not data.strip():
        raise MeshFileError(f"The file {name!r} is empty.", "Export the mesh again and open the new file.")
    if file_type == "gltf":
        _check_gltf_uris(data, name, source.parent if isinstance(source, Path) else None)
    kwargs = {"process": False}
    if file_type == "obj":
        kwargs["maintain_order"] = True
    try:
        if isinstance(source, Path):   # from the file itself, so materials and textures beside it resolve
            geom = trimesh.load(str(source), file_type=file_type, **kwargs)
        else:
            geom = trimesh.load(io.BytesIO(data), file_type=file_type, **kwargs)
    except Exception as exc:  # every parser's own error means the same thing to a user
        raise MeshFileError(f"{name!r} could not be read as {file_type.upper()}: {_explain(exc)}.",
                            "Check that it is a triangle mesh file, not damaged or of another format.") from None
    return geom, name, file_type


def _explain(exc: Exception) -> str:
    """What a parser's error means for the file, in a user's words (not numpy's)."""
    text = str(exc)
    if isinstance(exc, MemoryError) or "cannot reshape" in text or "size" in text and "shape" in text:
        return "its header promises more vertices or faces than the file holds (it is cut short or damaged)"
    if isinstance(exc, (UnicodeDecodeError,)):
        return "it holds bytes that are not text where text was expected"
    if isinstance(exc, (KeyError, IndexError)):
        return "a part the format needs is missing or refers to something that is not there"
    if isinstance(exc, (FileNotFoundError,)):
        return f"a file it refers to is missing ({Path(text).name[:60]})"
    return "its contents do not follow the format"


_NETWORK = ("http:", "https:", "ftp:", "ftps:", "file:", "//")


def _check_gltf_uris(data: bytes, name: str, folder) -> None:
    """A .gltf's buffers and images must be embedded (``data:``) or files in its own folder."""
    import json
    try:
        doc = json.loads(data.decode("utf-8-sig"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        raise MeshFileError(f"{name!r} is not a glTF file: it is not JSON text.",
                            "Open a .gltf (JSON) or .glb (binary) file.") from None
    if not isinstance(doc, dict):
        raise MeshFileError(f"{name!r} is not a glTF file.", "Open a .gltf (JSON) or .glb (binary) file.")
    for kind in ("buffers", "images"):
        for i, item in enumerate(doc.get(kind) or []):
            uri = item.get("uri") if isinstance(item, dict) else None
            if not isinstance(uri, str) or uri.startswith("data:"):
                continue
            if uri.lower().startswith(_NETWORK):
                raise MeshFileError(f"{name!r} takes its {kind[:-1]} {i} from the network ({uri[:80]}); "
                                    "creator_nb reads only files beside the glTF.",
                                    "Download that file into the glTF's folder and point the uri at it, "
                                    "or export the model as one .glb.")
            if folder is None or uri.startswith(("/", "\\")) or ".." in Path(uri).parts:
                raise MeshFileError(f"{name!r} takes its {kind[:-1]} {i} from {uri[:80]!r}, outside its own folder.",
                                    "Keep the glTF's files in its folder, or export the model as one .glb.")


def _texture_of(mesh):
    """(UV (n,2) or None, texture (h,w,4) uint8 or None) of a trimesh mesh."""
    vis = getattr(mesh, "visual", None)
    uv = getattr(vis, "uv", None)
    if uv is None or len(uv) != len(mesh.vertices):
        return None, None
    mat = getattr(vis, "material", None)
    img = None
    for attr in ("image", "baseColorTexture"):
        img = getattr(mat, attr, None) if mat is not None else None
        if img is not None:
            break
    tex = None
    if img is not None:
        tex = np.asarray(img.convert("RGBA"), dtype=np.uint8)
        # trimesh gives a file without a material its own 2x2 placeholder (empty_material)
        import trimesh
        placeholder = np.asarray(trimesh.visual.material.empty_material().image.convert("RGBA"))
        if tex.shape == placeholder.shape and np.array_equal(tex, placeholder):
            tex = None
    return np.asarray(uv, dtype=np.float64), tex


def load_mesh(source, file_type: str | None = None, name: str | None = None) -> Model:
    """Read a triangle mesh into a :class:`~creator_nb.model.scene.Model`, vertex order as in the file.

    Parameters
    ----------
    source : str, pathlib.Path, bytes or an ipywidgets FileUpload item
    file_type : str, optional
        ``'obj'``, ``'ply'``, ``'stl'``, ``'off'``, ``'glb'`` or ``'gltf'``; by default the file's extension.
    name : str, optional
        The model's name (default: the file's stem).

    Returns
    -------
    Model
        ``V (n, 3)`` exactly as stored in the file, ``F (m, 3)``, ``UV (n, 2)`` and the
        texture when the file has them (else zeros and a neutral texture). ``meta`` holds
        ``source``, ``format``, ``mesh_report`` (see :func:`mesh_report`) and the view transform
        (``meta[VIEW_KEY]``). STL files, which store every triangle's corners separately,
        have corners at identical positions joined (``meta['stl_welded']``).

    Raises
    ------
    MeshFileError
        A missing, empty or unreadable file, a point cloud, a mesh without triangles, or
        non-finite coordinates.
    """
    import trimesh
    geom, stem, ftype = _read(source, file_type)
    name = name or stem
    if isinstance(geom, trimesh.Scene):
        meshes = [g for g in geom.geometry.values() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        if not meshes:
            clouds = [g for g in geom.geometry.values() if len(getattr(g, "vertices", ())) > 0]
            if clouds:
                raise MeshFileError(f"{name!r} holds points but no triangles (a point cloud).",
                                    "Reconstruct a surface first (e.g. Poisson reconstruction), then open the mesh.")
            raise MeshFileError(f"{name!r} holds no triangle mesh (it is empty or not a mesh file).",
                                "Open a file with faces: OBJ, PLY, STL, OFF or GLB.")
        mesh = meshes[0] if len(meshes) == 1 and not geom.graph.nodes_geometry[1:] else geom.to_geometry()
    elif isinstance(geom, trimesh.PointCloud):
        raise MeshFileError(f"{name!r} holds {len(geom.vertices):,} points but no triangles (a point cloud).",
                            "Reconstruct a surface first (e.g. Poisson reconstruction), then open the mesh.")
    else:
        mesh = geom
    V = np.asarray(mesh.vertices, dtype=np.float64)
    F = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    if not len(F) or not len(V):
        raise MeshFileError(f"{name!r} holds no triangles.", "Open a file with faces: OBJ, PLY, STL, OFF or GLB.")
    if not np.isfinite(V).all():
        bad = int(np.flatnonzero(~np.isfinite(V).all(axis=1))[0])
        raise MeshFileError(f"{name!r} has non-finite coordinates (first at vertex {bad}).",
                            "Fix or re-export the mesh.")
    if F.min() < 0 or F.max() >= len(V):
        raise MeshFileError(f"{name!r} has triangles naming vertices that do not exist.", "Re-export the mesh.")
    UV, tex = _texture_of(mesh)
    meta = {"source": str(source) if isinstance(source, (str, os.PathLike)) else stem, "format": ftype}
    if ftype == "stl":
        diag = float(np.linalg.norm(np.ptp(V, axis=0)))
        V2, F2, _ = mesh_repair.merge_duplicates(V, F, SAME_POINT * diag)
        meta["stl_welded"] = int(len(V) - len(V2))
        V, F, UV, tex = V2, F2, None, None
    if UV is None:
        UV = np.zeros((len(V), 2))
        tex = None
    if tex is None:
        tex = neutral_texture()
    scale, offset = view_transform(V)
    meta[VIEW_KEY] = {"scale": scale, "offset": offset.tolist()}
    report = check_mesh(V, F)
    meta["mesh_report"] = report.to_dict()
    meta["warnings"] = report.problems()
    return Model(name=name, V=V, F=F, UV=UV, texture=tex, meta=meta)


def mesh_report(model: Model) -> MeshReport:
    """Check a model's mesh now (holes, islands, non-manifold edges, degenerate triangles, duplicates).

    Returns
    -------
    MeshReport
        Print it, or read ``.problems()`` for one sentence per finding.
    """
    return check_mesh(model.V, model.F)


def repair_mesh(model: Model, *, fill_holes: bool = False, remove_degenerate: bool = False,
                merge_duplicates: bool = False, remove_unreferenced: bool = False,
                keep_largest_island: bool = False, max_hole_size: int | None = None):
    """Repair only what is asked; return a new model and what was done.

    Vertex order is kept: filled holes append their centre vertices at the end; merging,
    dropping unreferenced vertices or islands removes vertices but keeps the others in
    order. ``meta['vertex_index']`` then maps each old vertex to its new index (-1 removed),
    so handles can follow.

    Parameters
    ----------
    model : Model
        Not changed.
    fill_holes, remove_degenerate, merge_duplicates, remove_unreferenced, keep_largest_island : bool
    max_hole_size : int, optional
        Leave holes with more boundary edges open.

    Returns
    -------
    repaired : Model
    done : list of str
        One sentence per repair made.
    """
    V = np.asarray(model.V, dtype=np.float64)
    F = np.asarray(model.F, dtype=np.int64)
    UV = np.asarray(model.UV if model.UV is not None else np.zeros((len(V), 2)), dtype=np.float64)
    index = np.arange(len(V))
    done = []
    if not any((fill_holes, remove_degenerate, merge_duplicates, remove_unreferenced, keep_largest_island)):
        raise MeshFileError("repair_mesh was asked to repair nothing.",
                            "Pass fill_holes=True, merge_duplicates=True, ... for the repairs you want.")

    def follow(idx):
        nonlocal V, UV, index
        keep = idx >= 0
        newUV = np.zeros((int(idx.max()) + 1 if keep.any() else 0, 2))
        newUV[idx[keep]] = UV[keep]
        UV = newUV
        index = np.where(index >= 0, idx[np.maximum(index, 0)], -1)

    rep = check_mesh(V, F)
    if remove_degenerate and len(rep.degenerate_faces):
        F = mesh_repair.remove_degenerate(V, F, rep.degenerate_faces)
        done.append(f"removed {len(rep.degenerate_faces)} degenerate triangle(s)")
    if merge_duplicates and len(rep.duplicate_vertices):
        diag = float(np.linalg.norm(np.ptp(V, axis=0)))
        n0 = len(V)
        V, F, idx = mesh_repair.merge_duplicates(V, F, SAME_POINT * diag)
        follow(idx)
        done.append(f"merged {n0 - len(V)} duplicate vertex(es)")
    if keep_largest_island:
        n0, f0 = len(V), len(F)
        V2, F2, idx = mesh_repair.keep_islands(V, F, largest_only=True)
        if len(V2) < n0:
            V, F = V2, F2
            follow(idx)
            done.append(f"kept the largest island: removed {n0 - len(V)} vertices, {f0 - len(F)} triangles")
    if remove_unreferenced:
        used = np.zeros(len(V), bool)
        used[F.ravel()] = True
        if not used.all():
            n0 = len(V)
            V, F, idx = mesh_repair.compact(V, F, used)
            follow(idx)
            done.append(f"removed {n0 - len(V)} unreferenced vertex(es)")
    if fill_holes:
        n0 = len(V)
        V, F, filled = mesh_repair.fill_holes(V, F, max_size=max_hole_size)
        if filled:
            # a cap's centre takes the mean texture coordinate of its loop
            UV = np.concatenate([UV, np.zeros((len(V) - n0, 2))])
            done.append(f"filled {filled} hole(s) (one new vertex each, at the end)")
    if not done:
        done.append("nothing needed repairing")
    meta = dict(model.meta)
    meta["mesh_report"] = check_mesh(V, F).to_dict()
    meta["warnings"] = check_mesh(V, F).problems()
    meta["repairs"] = list(meta.get("repairs", [])) + done
    if not np.array_equal(index, np.arange(len(model.V))):
        meta["vertex_index"] = index.tolist()
    out = Model(name=model.name, V=V, F=F, UV=UV, texture=model.texture, meta=meta)
    return out, done
