"""Handles: labelled regions, keyframes with linear interpolation, ARAP frames cached and invalidated, saved."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from creator_nb.errors import CreatorError
from creator_nb.pipelines.anima.deformer import HandleDeformer
from creator_nb.model.handles import HandleError, Handles, lerp_keys
from creator_nb.model.scene import Model, Scene


def bar_model():
    m = trimesh.creation.box(extents=(2.0, 0.4, 0.4))
    for _ in range(3):
        m = m.subdivide()
    V, F = np.asarray(m.vertices), np.asarray(m.faces, dtype=np.int64)
    return Model(name="bar", V=V, F=F, UV=np.zeros((len(V), 2)), texture=np.full((2, 2, 4), 200, np.uint8))


def with_handles():
    model = bar_model()
    V = model.V
    h = Handles()
    h.add("left end", np.flatnonzero(V[:, 0] < -0.95), V)
    h.add("right end", np.flatnonzero(V[:, 0] > 0.95), V)
    model.handles = h
    return model, h


def test_add_move_and_read():
    model, h = with_handles()
    assert h.labels == ["left end", "right end"] and len(h) == 2 and "left end" in h
    np.testing.assert_array_equal(h.bc, h.rest)
    c0 = h.centroid("right end")
    h.move("right end", [0, 0.5, 0])
    np.testing.assert_allclose(h.centroid("right end"), c0 + [0, 0.5, 0])
    np.testing.assert_allclose(h.centroid("left end"), h.centroid("left end", rest=True))
    h.move_to("left end", [-1, 1, 0])
    np.testing.assert_allclose(h.centroid("left end"), [-1, 1, 0], atol=1e-12)
    h.reset()
    np.testing.assert_array_equal(h.bc, h.rest)


def test_bad_edits_keep_the_handles():
    model, h = with_handles()
    before = (list(h.labels), h.b.copy())
    with pytest.raises(HandleError, match="already belongs"):
        h.add("again", h.vertices("left end")[:2], model.V)
    with pytest.raises(HandleError, match="already a handle"):
        h.add("left end", [5], model.V)
    with pytest.raises(HandleError, match="no handle"):
        h.move("nose", [0, 0, 1])
    with pytest.raises(HandleError, match="name"):
        h.add("  ", [5], model.V)
    with pytest.raises(CreatorError):
        h.b = h.b[:-1]               # arrays out of step are refused ...
    assert h.labels == before[0] and np.array_equal(h.b, before[1])   # ... and nothing changed


def test_remove_and_rename():
    model, h = with_handles()
    n_left = len(h.vertices("left end"))
    h.set_key(0.0)
    h.remove("left end")
    assert h.labels == ["right end"] and len(h.b) == len(h.vertices("right end"))
    assert h.key_bc.shape == (1, len(h.b), 3)
    h.rename("right end", "tail")
    assert h.labels == ["tail"] and n_left > 0


def test_keys_interpolate_linearly():
    model, h = with_handles()
    h.set_key(0.0)
    h.move("right end", [0, 1.0, 0])
    h.set_key(2.0)
    mid = h.positions_at(1.0)
    np.testing.assert_allclose(mid, 0.5 * (h.key_bc[0] + h.key_bc[1]))
    np.testing.assert_allclose(h.positions_at(-1.0), h.key_bc[0])
    np.testing.assert_allclose(h.positions_at(5.0), h.key_bc[1])
    h.set_key(2.0, h.rest)             # replacing a key at the same time
    assert len(h.key_times) == 2
    h.remove_key(2.0)
    assert list(h.key_times) == [0.0]
    with pytest.raises(HandleError, match="no key"):
        h.remove_key(7.0)


def test_lerp_keys_hits_keys():
    times = np.array([0.0, 1.0, 3.0])
    vals = np.arange(3 * 4 * 3, dtype=float).reshape(3, 4, 3) ** 1.5
    for t, v in zip(times, vals):
        np.testing.assert_allclose(lerp_keys(times, vals, t), v)


def test_adding_a_handle_after_keys_keeps_it_still():
    model, h = with_handles()
    h.set_key(0.0)
    h.set_key(1.0)
    h.add("middle", [int(np.argmin(np.abs(model.V[:, 0])))], model.V)
    assert h.key_bc.shape == (2, len(h.b), 3)
    np.testing.assert_allclose(h.positions_at(0.5)[-1], h.rest[-1])


def test_deformer_frames_cached_and_invalidated():
    model, h = with_handles()
    h.set_key(0.0)
    h.move("right end", [0, 0.6, 0])
    h.set_key(1.0)
    d = HandleDeformer(model)
    U0 = d.frame(0, fps=4)
    np.testing.assert_allclose(U0, model.V, atol=1e-9)    # the first key is the rest pose
    frames = d.frames(fps=4)
    assert len(frames) == 5 and d.cached_frames == [0, 1, 2, 3, 4]
    assert d.frame(4, fps=4) is frames[-1]               # cached
    np.testing.assert_array_equal(frames[-1][h.b], h.key_bc[1])
    # frames move monotonically up at the right end
    tip = [f[h.vertices("right end")].mean(axis=0)[1] for f in frames]
    assert np.all(np.diff(tip) > 0)
    h.set_key(1.0)                                       # editing a key empties the cache
    assert d.cached_frames == []
    d.frame(2, fps=4)
    h.add("middle", [int(np.argmin(np.abs(model.V[:, 0])))], model.V)   # a new handle: new factorisation
    assert d.cached_frames == [] and d._data is None
    d.close()


def test_deformer_live_solve_and_errors():
    model = bar_model()
    d = HandleDeformer(model, tol=1e-8, max_iter=3000)
    with pytest.raises(CreatorError, match="no handles"):
        d.solve()
    model.handles = Handles()
    model.handles.add("end", np.flatnonzero(model.V[:, 0] > 0.95), model.V)
    U = d.solve()
    np.testing.assert_allclose(U, model.V, atol=1e-9)
    model.handles.move("end", [0, 0.1, 0])
    U = d.solve()
    assert d.last_iterations >= 0 and np.isfinite(d.last_energy)
    np.testing.assert_array_equal(U[model.handles.b], model.handles.bc)
    np.testing.assert_allclose(U, model.V + [0, 0.1, 0], atol=1e-3)   # one handle: (nearly) a translation


def test_handles_saved_with_the_scene(tmp_path):
    model, h = with_handles()
    h.move("right end", [0, 0.25, 0])
    h.set_key(0.0, h.rest)
    h.set_key(1.5)
    scene = Scene()
    scene.add_model(model)
    scene.save(tmp_path / "s.creator.zip")
    back = Scene.load(tmp_path / "s.creator.zip").models[0].handles
    assert isinstance(back, Handles) and back.labels == h.labels
    for name in ("b", "group", "rest", "bc", "key_times", "key_bc"):
        np.testing.assert_array_equal(getattr(back, name), getattr(h, name))


def test_a_steady_drag_is_predicted_and_costs_fewer_iterations():
    # the deformer starts each drag solve from a secant prediction of the last two results;
    # the same drag warm started from the last result only needs more iterations
    from creator_nb.algorithms.deform import arap
    model, h = with_handles()
    right = h.vertices("right end")
    path = [model.V[right] + [0.0, 0.06 * k, 0.02 * k] for k in range(1, 9)]
    d = HandleDeformer(model, tol=1e-4, max_iter=500)
    iters = []
    for p in path:
        bc = h.bc.copy()
        bc[np.isin(h.b, right)] = p
        d.solve(bc)
        iters.append(d.last_iterations)
    U_pred = d.solve(bc)
    data = d.data()
    plain, U = [], model.V
    for p in path:
        bc = h.bc.copy()
        bc[np.isin(h.b, right)] = p
        U, info = arap.solve(data, bc, initial=U, tol=1e-4, max_iter=500, return_info=True)
        plain.append(info.iterations)
    assert sum(iters[2:]) < 0.7 * sum(plain[2:]), (iters, plain)
    E_star = arap.solve(data, bc, initial=U, tol=-1.0, max_iter=400, return_info=True)[1].energies[-1]
    assert arap.energy(data, U_pred) - E_star <= 3e-4 * abs(E_star)
