import numpy as np

from creator_nb.algorithms.sketch.inflate import (
    boundary_distance,
    height_field,
    medial_balls,
    mirror_stitch,
    split_chords,
)
from creator_nb.algorithms.sketch.triangulate import boundary_edges, triangulate_loops
from tests.conftest import circle


def flat(loops, max_area):
    V, F = triangulate_loops(loops, max_area)
    isb = np.zeros(len(V), bool)
    isb[boundary_edges(F).ravel()] = True
    return V, F, isb


def brute_distance(Q, V, E):
    a, b = V[E[:, 0]], V[E[:, 1]]
    d = b - a
    t = np.clip(((Q[:, None] - a) * d).sum(-1) / (d * d).sum(-1), 0, 1)
    return np.linalg.norm(Q[:, None] - (a + t[..., None] * d), axis=-1).min(1)


def test_boundary_distance_matches_brute_force():
    V, F, isb = flat([circle(0, 0, 50, 90)], 8.0)
    E = boundary_edges(F)
    rng = np.random.default_rng(1)
    Q = rng.uniform(-60, 60, (500, 2))
    assert np.allclose(boundary_distance(Q, V, E), brute_distance(Q, V, E), atol=1e-9)


def test_disc_height_is_a_hemisphere():
    R = 80.0
    V, F, isb = flat([circle(0, 0, R, 240)], 10.0)
    E = boundary_edges(F)
    D = boundary_distance(V, V, E)
    C, Rb = medial_balls(V[isb], [circle(0, 0, R, 240)], cell=1.0)
    h = height_field(V, D, "circular", C, Rb)
    r = np.linalg.norm(V, axis=1)
    expected = np.sqrt(np.maximum(R * R - r * r, 0))
    assert np.abs(h - expected).max() < 0.03 * R
    # for a disc the local radius is the global one: MagicToon's eq. 1
    hg = height_field(V, D, "circular-global")
    assert np.abs(hg - expected).max() < 0.03 * R


def test_thin_part_is_not_a_fin():
    # a 200 x 200 body with a 20-px-wide, 150-px-long leg
    shape = np.array([[0, 0], [200, 0], [200, 200], [110, 200], [110, 350], [90, 350], [90, 200], [0, 200]], float)
    dense = np.vstack([np.linspace(shape[i], shape[(i + 1) % 8], 60, endpoint=False) for i in range(8)])
    V, F, isb = flat([dense], 10.0)
    E = boundary_edges(F)
    D = boundary_distance(V, V, E)
    C, Rb = medial_balls(V[isb], [dense], cell=1.0)
    local = height_field(V, D, "circular", C, Rb)
    glob = height_field(V, D, "circular-global")
    leg = (V[:, 1] > 260) & (V[:, 1] < 330)
    # the leg's half-width is 10 px: a round leg is at most ~10 px high
    assert local[leg].max() <= 10.5
    assert glob[leg].max() > 2.5 * local[leg].max()   # one global radius makes a fin


def test_split_chords_removes_interior_edges_between_boundary_vertices():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    V, F = sq, np.array([[0, 1, 2], [0, 2, 3]])
    isb = np.ones(4, bool)
    V2, F2, isb2 = split_chords(V, F, isb)
    assert len(V2) == 5 and not isb2[4] and len(F2) == 4
    E = np.concatenate([F2[:, [0, 1]], F2[:, [1, 2]], F2[:, [2, 0]]])
    interior = [e for e in map(tuple, np.sort(E, 1)) if isb2[e[0]] and isb2[e[1]]]
    # every edge between two boundary vertices is now a boundary edge (used once)
    from collections import Counter
    cnt = Counter(map(tuple, np.sort(E, 1)))
    assert all(cnt[e] == 1 for e in interior)
    a, b = V2[F2[:, 1]] - V2[F2[:, 0]], V2[F2[:, 2]] - V2[F2[:, 0]]
    assert ((a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]) > 0).all()


def test_mirror_stitch_shares_the_boundary():
    V, F, isb = flat([circle(0, 0, 30, 40)], 20.0)
    V, F, isb = split_chords(V, F, isb)
    h = np.where(isb, 0, 5.0)
    X, G, src = mirror_stitch(V, F, h, isb)
    assert len(X) == len(V) + (~isb).sum()
    assert np.allclose(X[src[len(V):], :2], X[len(V):, :2])
    assert (X[len(V):, 2] < 0).all()
    import trimesh
    tm = trimesh.Trimesh(X, G, process=False)
    assert tm.is_watertight and tm.is_winding_consistent
