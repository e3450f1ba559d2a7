"""Benchmark (prints figures, asserts nothing): the static renderer against references.

For the built-in bear made at ~3k, ~10k and ~50k vertices, seen from the
viewport's camera turned by (15, -30) degrees, it prints

1. :func:`creator_nb.pictures.render.render_models` time at 480 x 480 with supersample
   1 and 2 (Lambert), and with toon shading and a wireframe;
2. the "before": matplotlib's per-face rendering (``Poly3DCollection``, one
   texel per triangle and one Lambert value per face, drawn to an Agg canvas of
   the same size), as the notebooks drew models before the renderer;
3. the reference for the z-buffer: Intel Embree through trimesh
   (``trimesh.ray.ray_pyembree``, needs the ``embreex`` package), one ray per
   pixel centre from the same camera. It prints the time, the coverage IoU of
   the two masks and the share of the pixels both cover where the first face
   hit is the same one (faces differ only where a pixel centre falls on a
   shared edge, or by depth ties on the silhouette).

4. the reference for the shading: OpenGL through ``moderngl`` (Mesa's llvmpipe
   software rasteriser, EGL, no display), the same camera, lights, per-pixel
   Lambert and linear texture filter in GLSL, rendered at the same supersampled
   size and box-filtered the same way. It prints the time (draw and read back,
   the context and upload made once) and the mean and 99th-percentile colour
   difference against ours, in 0-255 units.

Times are medians of ``--repeats`` wall-clock runs; on a shared machine single
runs vary by up to 2x.

Run::

    python benchmarks/bench_render.py
    python benchmarks/bench_render.py --sizes 10000 --repeats 5
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import creator_nb  # noqa: E402
from creator_nb.pipelines.sketch.examples import example_strokes  # noqa: E402
from creator_nb.algorithms.mesh.normals import face_normals  # noqa: E402
from creator_nb.pipelines.sketch.raster import render_strokes  # noqa: E402
from creator_nb.pictures.render import render_models, visible_faces  # noqa: E402
from creator_nb.pictures.view_setup import DEFAULT_CAMERA  # noqa: E402

SIZE = 480


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def matplotlib_before(model):
    """The old per-face picture: each triangle one flat colour (texel at its UV centroid)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    fig = plt.figure(figsize=(SIZE / 100, SIZE / 100), dpi=100)
    ax = fig.add_subplot(projection="3d")
    V, F = np.asarray(model.V), np.asarray(model.F)
    L = np.array([0.3, 0.4, 1.0]) / np.linalg.norm([0.3, 0.4, 1.0])
    shade = 0.35 + 0.65 * np.clip(face_normals(V, F) @ L, 0, 1)
    tex = model.texture
    uv = model.UV[F].mean(axis=1)
    x = np.clip((uv[:, 0] * tex.shape[1]).astype(int), 0, tex.shape[1] - 1)
    y = np.clip(((1 - uv[:, 1]) * tex.shape[0]).astype(int), 0, tex.shape[0] - 1)
    ax.add_collection3d(Poly3DCollection(V[F], facecolors=np.clip(tex[y, x, :3] / 255 * shade[:, None], 0, 1),
                                         edgecolors="none"))
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_zlim(-1, 1)
    ax.view_init(elev=15, azim=-30, vertical_axis="y")
    fig.canvas.draw()
    plt.close(fig)


def pixel_rays(camera, width, height):
    """Ray origins and unit directions (width*height, 3) through the pixel centres, row by row."""
    M = camera.view_matrix()
    R = M[:3, :3]                      # rows: camera x, y, z axes in world coordinates
    t = np.tan(np.radians(camera.fov) / 2)
    xs = ((np.arange(width) + 0.5) / width * 2 - 1) * t * (width / height)
    ys = (1 - (np.arange(height) + 0.5) / height * 2) * t
    X, Y = np.meshgrid(xs, ys)
    d_cam = np.stack([X.ravel(), Y.ravel(), -np.ones(X.size)], axis=1)
    d = d_cam @ R
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.tile(np.asarray(camera.position, float), (len(d), 1)), d


def embree_first_faces(model, camera, width, height):
    from trimesh.ray.ray_pyembree import RayMeshIntersector
    mesh = model.to_trimesh()
    origins, dirs = pixel_rays(camera, width, height)
    faces = RayMeshIntersector(mesh).intersects_first(origins, dirs)
    return faces.reshape(height, width)


_VERT = """
#version 330
uniform mat4 mvp;
in vec3 in_pos; in vec3 in_norm; in vec2 in_uv;
out vec3 v_norm; out vec2 v_uv;
void main() { v_norm = in_norm; v_uv = in_uv; gl_Position = mvp * vec4(in_pos, 1.0); }
"""
_FRAG = """
#version 330
uniform sampler2D tex;
uniform vec3 dir0; uniform vec3 dir1; uniform float int0; uniform float int1; uniform float ambient;
in vec3 v_norm; in vec2 v_uv; out vec4 color;
void main() {
    vec3 n = normalize(v_norm);
    float light = ambient + int0 * max(dot(n, dir0), 0.0) + int1 * max(dot(n, dir1), 0.0);
    color = vec4(clamp(texture(tex, v_uv).rgb * light, 0.0, 1.0), 1.0);
}
"""


class GLReference:
    """One model drawn by OpenGL (moderngl on EGL) with the viewport's camera and lights, per-pixel Lambert."""

    def __init__(self, model, camera, width, height, supersample):
        import moderngl
        from creator_nb.algorithms.mesh.normals import vertex_normals
        from creator_nb.pictures.view_setup import BACKGROUND, DEFAULT_LIGHTS
        from matplotlib.colors import to_rgb
        self.ctx = moderngl.create_standalone_context(backend="egl")
        self.W, self.H, self.s = width * supersample, height * supersample, supersample
        self.width, self.height = width, height
        V = np.asarray(model.V, np.float32)
        data = np.hstack([V, vertex_normals(model.V, model.F).astype(np.float32),
                          np.asarray(model.UV, np.float32)]).astype(np.float32)
        prog = self.ctx.program(vertex_shader=_VERT, fragment_shader=_FRAG)
        f = 1 / np.tan(np.radians(camera.fov) / 2)
        n, fa = camera.near, camera.far
        P = np.array([[f / (width / height), 0, 0, 0], [0, f, 0, 0],
                      [0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)], [0, 0, -1, 0]])
        prog["mvp"].write((P @ camera.view_matrix()).T.astype("f4").tobytes())   # column-major
        L = DEFAULT_LIGHTS
        for k, light in enumerate(L.directional[:2]):
            prog[f"dir{k}"].value = tuple(light.direction)
            prog[f"int{k}"].value = light.intensity
        prog["ambient"].value = L.ambient
        tex = np.ascontiguousarray(np.flipud(model.texture[..., :3]))      # GL rows start at the bottom
        self.tex = self.ctx.texture((tex.shape[1], tex.shape[0]), 3, tex.tobytes())
        self.tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.tex.repeat_x = self.tex.repeat_y = False
        vbo = self.ctx.buffer(data.tobytes())
        ibo = self.ctx.buffer(np.asarray(model.F, np.int32).tobytes())
        self.vao = self.ctx.vertex_array(prog, [(vbo, "3f 3f 2f", "in_pos", "in_norm", "in_uv")], ibo)
        self.fbo = self.ctx.simple_framebuffer((self.W, self.H))
        self.bg = to_rgb(BACKGROUND)
        self.moderngl = moderngl

    def render(self):
        ctx = self.ctx
        self.fbo.use()
        ctx.enable(self.moderngl.DEPTH_TEST | self.moderngl.CULL_FACE)
        ctx.clear(*self.bg, 1.0)
        self.tex.use(0)
        self.vao.render()
        img = np.frombuffer(self.fbo.read(components=3), np.uint8).reshape(self.H, self.W, 3)[::-1]
        img = img.astype(np.float32).reshape(self.height, self.s, self.width, self.s, 3).mean(axis=(1, 3))
        return np.round(img).astype(np.uint8)

    def release(self):
        self.ctx.release()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[3000, 10000, 50000])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cpus, python {platform.python_version()}, numpy {np.__version__}")
    print(f"load average at start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    try:
        import embreex  # noqa: F401
        have_embree = True
    except ImportError:
        have_embree = False
        print("embreex is not installed: no Embree reference (pip install embreex)")
    try:
        import moderngl
        moderngl.create_standalone_context(backend="egl").release()
        have_gl = True
    except Exception as exc:  # no moderngl, or no EGL on this machine
        have_gl = False
        print(f"no OpenGL reference ({type(exc).__name__}: {exc}; pip install moderngl, needs EGL)")
    strokes = example_strokes("bear")
    image = render_strokes(strokes, 600, 450)
    cam = DEFAULT_CAMERA.orbit(15, -30)
    print(f"\n{SIZE}x{SIZE} px, camera orbit (15, -30) deg, median of {args.repeats} runs, seconds")
    head = (f"{'vertices':>8} {'faces':>7} | {'ours ss1':>8} {'ours ss2':>8} {'toon+wire':>9} | "
            f"{'mpl before':>10} | {'embree':>7} {'IoU':>7} {'same face':>9} | {'GL ss2':>7} {'mean d':>6} "
            f"{'p99 d':>5}")
    print(head)
    print("-" * len(head))
    for n in args.sizes:
        model = creator_nb.from_strokes(strokes, image=image, target_vertices=n)
        t1 = median_time(lambda: render_models(model, width=SIZE, height=SIZE, camera=cam, supersample=1),
                         args.repeats)
        t2 = median_time(lambda: render_models(model, width=SIZE, height=SIZE, camera=cam, supersample=2),
                         args.repeats)
        t3 = median_time(lambda: render_models(model, width=SIZE, height=SIZE, camera=cam, supersample=2,
                                               shading="toon", wireframe=True), args.repeats)
        tm = median_time(lambda: matplotlib_before(model), max(1, args.repeats // 2))
        emb = ""
        if have_embree:
            te = median_time(lambda: embree_first_faces(model, cam, SIZE, SIZE), args.repeats)
            ref = embree_first_faces(model, cam, SIZE, SIZE)
            ours = visible_faces(model, width=SIZE, height=SIZE, camera=cam)
            a, b = ours >= 0, ref >= 0
            iou = (a & b).sum() / (a | b).sum()
            same = (ours[a & b] == ref[a & b]).mean()
            emb = f"{te:>7.3f} {iou:>7.4f} {same:>9.4f}"
        gl = ""
        if have_gl:
            ref = GLReference(model, cam, SIZE, SIZE, 2)
            ref.render()                                   # compile and upload outside the timing
            tg = median_time(ref.render, args.repeats)
            theirs = ref.render().astype(int)
            ref.release()
            ours = render_models(model, width=SIZE, height=SIZE, camera=cam, supersample=2)[..., :3].astype(int)
            d = np.abs(theirs - ours)
            gl = f"{tg:>7.3f} {d.mean():>6.2f} {np.percentile(d, 99):>5.0f}"
        print(f"{len(model.V):>8} {len(model.F):>7} | {t1:>8.3f} {t2:>8.3f} {t3:>9.3f} | {tm:>10.3f} | {emb} | {gl}")
    print(f"\nload average at end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
