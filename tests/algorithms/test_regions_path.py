"""Which regions a drag path crosses, also when the path leaves the picture."""
import time

import numpy as np
import pytest

from creator_nb.algorithms.photo.regions import regions_on_path


@pytest.fixture
def stripes():
    lab = np.zeros((40, 90), np.int32)
    lab[5:35, 5:25], lab[5:35, 35:55], lab[5:35, 65:85] = 1, 2, 3
    return lab


def test_a_path_across_the_map(stripes):
    assert regions_on_path(stripes, [(10, 20), (80, 20)]) == [1, 2, 3]


@pytest.mark.parametrize("far", [1e6, 1e12, 1e300])
def test_a_point_far_outside_costs_nothing_and_keeps_what_it_crossed(stripes, far):
    t0 = time.perf_counter()
    got = regions_on_path(stripes, [(10, 20), (45, 20), (far, 20)])
    assert time.perf_counter() - t0 < 2
    assert got == [1, 2, 3]
    assert regions_on_path(stripes, [(-far, -far), (far, -far)]) == []


def test_a_diagonal_that_enters_from_outside(stripes):
    assert regions_on_path(stripes, [(-1000, 20), (40, 20)]) == [1, 2]


@pytest.mark.parametrize("step", [0.0, -1.0, float("nan")])
def test_a_step_that_samples_nothing_is_refused(stripes, step):
    from creator_nb.errors import CreatorError
    with pytest.raises(CreatorError, match="step must be a positive"):
        regions_on_path(stripes, [(10, 20), (80, 20)], step=step)
