"""Handles moved to values at the boundary end in a HandleError, and keep their last position."""
import numpy as np
import pytest
import trimesh

from creator_nb.model.handles import HandleError, Handles


@pytest.fixture
def handles():
    V = np.asarray(trimesh.creation.box(extents=(1, 3, 1)).subdivide().vertices)
    h = Handles()
    h.add("top", np.flatnonzero(V[:, 1] > 1.4), V)
    h.move("top", (0.5, 0, 0))
    return h


@pytest.mark.parametrize("delta", [(np.nan, 0, 0), (0, np.inf, 0), "abc", (1, 2), None])
def test_a_move_to_nowhere_is_refused_and_loses_nothing(handles, delta):
    before = np.array(handles.bc)
    with pytest.raises(HandleError):
        handles.move("top", delta)
    np.testing.assert_array_equal(handles.bc, before)


def test_a_move_that_overflows_is_refused(handles):
    handles.move("top", (1e308, 0, 0))          # still finite
    before = np.array(handles.bc)
    with pytest.raises(HandleError, match="no finite position"):
        handles.move("top", (1e308, 0, 0))      # would be infinite
    np.testing.assert_array_equal(handles.bc, before)
