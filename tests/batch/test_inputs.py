"""Inputs of a batch run: folders, globs, CSV lists, output names, collisions, the output folder."""
from __future__ import annotations

import pytest

from creator_nb.batch.inputs import IMAGE_SUFFIXES, check_writable, find_inputs
from creator_nb.errors import BatchError


def touch(path, data=b"x"):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


def test_a_folder_is_searched_recursively_and_names_keep_subfolders(tmp_path):
    for rel in ("a/cat.png", "b/cat.png", "dog.JPG", "notes.txt", ".hidden.png"):
        touch(tmp_path / "in" / rel)
    jobs = find_inputs(tmp_path / "in", tmp_path / "out")
    assert [j.name for j in jobs] == ["a/cat", "b/cat", "dog"]
    assert {j.output("glb") for j in jobs} == {tmp_path / "out" / n for n in ("a/cat.glb", "b/cat.glb", "dog.glb")}


def test_every_image_suffix_is_found(tmp_path):
    for i, suf in enumerate(IMAGE_SUFFIXES):
        touch(tmp_path / "in" / f"p{i}{suf.upper() if i % 2 else suf}")
    assert len(find_inputs(tmp_path / "in", tmp_path / "out")) == len(IMAGE_SUFFIXES)


def test_an_output_folder_inside_the_input_folder_is_not_read_as_input(tmp_path):
    touch(tmp_path / "in" / "cat.png")
    touch(tmp_path / "in" / "out" / "cat.gif")          # a GIF made by an earlier run
    assert [j.name for j in find_inputs(tmp_path / "in", tmp_path / "in" / "out")] == ["cat"]


def test_a_folder_with_no_images_is_refused_at_start(tmp_path):
    touch(tmp_path / "in" / "readme.txt")
    with pytest.raises(BatchError, match="holds no photos") as e:
        find_inputs(tmp_path / "in", tmp_path / "out")
    assert e.value.hint


def test_a_glob_names_outputs_from_its_common_folder(tmp_path):
    for rel in ("x/1/a.jpg", "x/2/a.jpg", "x/2/b.png"):
        touch(tmp_path / rel)
    jobs = find_inputs(str(tmp_path / "x" / "**" / "*.jpg"), tmp_path / "out")
    assert [j.name for j in jobs] == ["1/a", "2/a"]
    with pytest.raises(BatchError, match="no file matches"):
        find_inputs(str(tmp_path / "x" / "*.tif"), tmp_path / "out")


def test_a_missing_path_is_refused(tmp_path):
    with pytest.raises(BatchError, match="does not exist"):
        find_inputs(tmp_path / "nothing", tmp_path / "out")


def test_outputs_that_would_collide_are_refused_before_anything_runs(tmp_path):
    touch(tmp_path / "in" / "cat.png")
    touch(tmp_path / "in" / "cat.jpg")
    touch(tmp_path / "in" / "Dog.png")
    touch(tmp_path / "in" / "dog.bmp")
    with pytest.raises(BatchError) as e:
        find_inputs(tmp_path / "in", tmp_path / "out")
    msg = e.value.message
    assert "2 pair(s)" in msg and "cat.jpg" in msg and "cat.png" in msg and "dog.bmp" in msg
    assert "name" in e.value.hint


def test_a_csv_lists_photos_joint_files_and_names(tmp_path):
    touch(tmp_path / "photos" / "a.png")
    touch(tmp_path / "photos" / "b.png")
    touch(tmp_path / "cfg" / "a.yaml", b"skeleton: []")
    csv = tmp_path / "list.csv"
    csv.write_text("image,joints,name\nphotos/a.png,cfg/a.yaml,first\nphotos/b.png,,\n")
    a, b = find_inputs(csv, tmp_path / "out")
    assert (a.name, a.joints, b.name, b.joints) == ("first", str(tmp_path / "cfg" / "a.yaml"), "photos/b", None)
    assert a.joint_file() == tmp_path / "cfg" / "a.yaml"


def test_a_char_cfg_beside_a_photo_is_its_joint_file(tmp_path):
    touch(tmp_path / "in" / "a.png")
    touch(tmp_path / "in" / "char_cfg.yaml", b"skeleton: []")
    (job,) = find_inputs(tmp_path / "in", tmp_path / "out")
    assert job.joint_file() == tmp_path / "in" / "char_cfg.yaml"


@pytest.mark.parametrize("text, match", [
    ("photo\na.png\n", "no 'image' column"),
    ("image,joints\n,\n", "line 2: the image column is empty"),
    ("image,joints\na.png,missing.yaml\n", "line 2: the joint file"),
])
def test_a_bad_csv_names_its_line(tmp_path, text, match):
    touch(tmp_path / "a.png")
    csv = tmp_path / "list.csv"
    csv.write_text(text)
    with pytest.raises(BatchError, match=match):
        find_inputs(csv, tmp_path / "out")


def test_two_csv_rows_with_one_name_collide(tmp_path):
    touch(tmp_path / "a.png")
    touch(tmp_path / "b.png")
    csv = tmp_path / "list.csv"
    csv.write_text("image,name\na.png,same\nb.png,same\n")
    with pytest.raises(BatchError, match="same outputs"):
        find_inputs(csv, tmp_path / "out")


def test_an_output_folder_that_cannot_be_written_is_refused(tmp_path):
    blocker = touch(tmp_path / "file.txt")
    with pytest.raises(BatchError, match="cannot write in the output folder") as e:
        check_writable(blocker / "out")
    assert e.value.hint
    assert check_writable(tmp_path / "new" / "out").is_dir()
    assert list((tmp_path / "new" / "out").iterdir()) == []       # the probe file is gone
