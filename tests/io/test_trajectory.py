import numpy as np
import pytest

from creator_nb.pipelines.animate.clips import path_clip
from creator_nb.errors import MotionFileError
from creator_nb.io.trajectory import read_trajectory_csv, write_trajectory_csv


def test_round_trip_and_recorded_timing(tmp_path):
    t = np.array([0.0, 0.5, 1.0, 3.0])                     # slow at the end
    P = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0.0]])
    path = write_trajectory_csv(tmp_path / "walk.csv", t, P)
    t2, P2 = read_trajectory_csv(path)
    assert np.allclose(t2, t) and np.allclose(P2, P)
    c = path_clip(P2, times=t2, smooth=0)
    assert c.end_time == pytest.approx(3.0)
    assert np.allclose(c.sample_transform(1.0)[0], [2, 0, 0], atol=1e-6)     # as recorded
    const = path_clip(P2, duration=3.0, smooth=0)
    assert np.allclose(const.sample_transform(1.0)[0], [1, 0, 0], atol=1e-6)  # constant speed


def test_header_separators_and_comments(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text("time;x;y;z\n# comment\n0;0;0;0\n1\t1\t0\t0\n2 2 0 1\n")
    t, P = read_trajectory_csv(p)
    assert len(t) == 3 and np.allclose(P[-1], [2, 0, 1])


@pytest.mark.parametrize("text,line,msg", [
    ("t,x,y,z\n0,0,0,0\n1,1,0\n", 3, "3 values"),
    ("t,x,y,z\n0,0,0,0\n0,1,0,0\n", 3, "does not come after"),
    ("t,x,y,z\n0,0,0,0\n1,nan,0,0\n", 3, "finite"),
    ("t,x,y,z\n0,0,0,0\n1,a,0,0\n", 3, "not four numbers"),
])
def test_bad_rows_name_the_line(tmp_path, text, line, msg):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(MotionFileError, match=msg) as e:
        read_trajectory_csv(p)
    assert f"line {line}" in str(e.value)


def test_too_few_samples(tmp_path):
    p = tmp_path / "one.csv"
    p.write_text("0,1,2,3\n")
    with pytest.raises(MotionFileError, match="at least two"):
        read_trajectory_csv(p)
