"""Scene files written by creator_nb 0.1 before the stage layout (commit given on the command line)."""
import sys
import numpy as np
import creator_nb
from creator_nb.examples import example_strokes
from creator_nb.scene import Scene, Model
from creator_nb.animation import two_endpoint_clip, path_clip
from creator_nb.motions import builtin_motion
from creator_nb.handles import Handles
from creator_nb.placement import ARPlane, ARScene
from creator_nb.algorithms import camera as cam

out = sys.argv[1]
# 1. a drawn model, rigged with the template, a bone clip and a two-endpoint clip
s = Scene()
s.set_strokes(example_strokes())
m = creator_nb.from_strokes(s.strokes)
s.add_model(m)
s.add_clip(two_endpoint_clip(end_position=(0.5, 0.2, 0.0), model=m), model=m)
s.save(f"{out}/drawn_two_endpoint.creator.zip")
# 2. a stick figure with a built-in motion and a path clip
from creator_nb.motions import stick_figure
s2 = Scene()
fig = stick_figure(height=1.6, detail=8, name="figure")
s2.add_model(fig)
s2.add_clip(builtin_motion("jump", fig.skeleton, model=fig), model=fig)
s2.add_clip(path_clip([(0, 0), (1, 0.5), (2, 0)], duration=3.0, target=fig.name), model=fig)
s2.save(f"{out}/figure_jump_path.creator.zip")
# 3. an ANIMA model with handles and keys, placed in a synthetic photo
import trimesh
box = trimesh.creation.box(extents=(1, 2, 0.5)).subdivide().subdivide()
s3 = Scene()
bm = Model(name="bar", V=np.asarray(box.vertices), F=np.asarray(box.faces))
top = np.nonzero(bm.V[:, 1] > 0.9)[0]; bottom = np.nonzero(bm.V[:, 1] < -0.9)[0]
h = Handles(); h.add("top", top, bm.V); h.add("bottom", bottom, bm.V)
h.set_key(0.0); h.move("top", (0.3, 0, 0)); h.set_key(1.0)
bm.handles = h
s3.add_model(bm)
print("saved", s3.save(f"{out}/anima_handles.creator.zip"))
# 4. a photo drawing's regions, placed twice on a plane found in a synthetic photo
from creator_nb.drawing import synthetic_drawing
img = synthetic_drawing(1)
img = img[0] if isinstance(img, tuple) else img
res = creator_nb.from_drawing(img)
s4 = Scene()
s4.set_models(res.models)
s4.drawing = res
from creator_nb.io.rgbd import ARPhoto
from creator_nb.algorithms.plane import ransac_plane
W, H = 160, 120
K = cam.intrinsics_from_fov(W, H, 60.0)
T = cam.look_at_pose([0, 1.5, 0], [0, 0.9, -1.0])
rays = cam.pixel_rays(K, W, H).reshape(-1, 3) @ T[:3, :3].T
t = np.where(rays[:, 1] < 0, -1.5 / np.minimum(rays[:, 1], -1e-9), 0)
depth = t.reshape(H, W)
rgb = np.full((H, W, 3), 180, np.uint8)
photo = ARPhoto(rgb=rgb, K=K, depth=depth, name="floor")
fit = ransac_plane(photo.points(), min_area=0.05)
s4.ar = ARScene(plane=ARPlane.from_fit(photo, fit))
s4.ar.click((80, 100), 0, s4.models[0].V)
s4.ar.click((100, 100), 0, s4.models[0].V, copy=True)
print("saved", s4.save(f"{out}/photo_regions_placed.creator.zip"), len(s4.ar.placements))
