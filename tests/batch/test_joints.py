"""auto_joints: the template's nine joints from a silhouette, on the procedural test set's exact masks."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.batch.joints import auto_joints
from creator_nb.errors import RigError
from creator_nb.pipelines.rig.rigging import PLACED_JOINTS, human_skeleton
from creator_nb.testsets.paper_photos import KINDS, photo


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("seed", [0, 3])
def test_joints_stand_like_a_figure_inside_its_box(kind, seed):
    mask = photo(kind, seed, size=(300, 400)).mask
    J = auto_joints(mask)
    assert set(J) == set(PLACED_JOINTS)
    ys, xs = np.nonzero(mask)
    for name, (x, y) in J.items():
        assert xs.min() <= x <= xs.max() and ys.min() <= y <= ys.max(), name
    assert J["head"][1] < J["neck"][1] < J["pelvis"][1]
    assert J["pelvis"][1] < min(J["left_foot"][1], J["right_foot"][1])
    assert J["left_hand"][0] > J["right_hand"][0] and J["left_shoulder"][0] > J["right_shoulder"][0]
    assert J["left_foot"][0] >= J["right_foot"][0]
    assert human_skeleton(J).k == 18        # the template takes them


def test_a_mask_with_nothing_or_a_line_is_refused():
    with pytest.raises(RigError, match="no silhouette"):
        auto_joints(np.zeros((50, 50), bool))
    line = np.zeros((50, 50), bool)
    line[10:40, 20] = True
    with pytest.raises(RigError, match="too thin") as e:
        auto_joints(line)
    assert "char_cfg.yaml" in e.value.hint
