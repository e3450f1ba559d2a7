import numpy as np
import pytest
import traitlets

from creator_nb.errors import InvalidStrokeError
from creator_nb.model.scene import Model, Scene, Stroke


def test_every_trait_has_help():
    for cls in (Scene, Model):
        for name, trait in cls.class_traits().items():
            assert trait.help, f"{cls.__name__}.{name} has no help"


def test_stroke_validation():
    s = Stroke([[0, 0], [1, 2]], "#AABBCC", 3)
    assert s.points.dtype == float and s.color == "#aabbcc"
    assert not s.points.flags.writeable
    with pytest.raises(InvalidStrokeError):
        Stroke([[0, 0, 0]])
    with pytest.raises(InvalidStrokeError):
        Stroke([[0, 0]], color="red")
    with pytest.raises(InvalidStrokeError):
        Stroke([[0, 0]], width=-1)
    with pytest.raises(InvalidStrokeError):
        Stroke([[0, 0]], tool="spray")


def test_model_array_validation():
    m = Model(V=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], F=[[0, 1, 2]])
    assert m.V.dtype == np.float64 and m.F.dtype == np.int64
    assert not m.V.flags.writeable
    with pytest.raises(traitlets.TraitError, match="shape"):
        Model(V=np.zeros((3, 2)))
    with pytest.raises(traitlets.TraitError, match="NaN"):
        Model(V=[[0, 0, np.nan]])
    with pytest.raises(traitlets.TraitError, match="int64"):
        Model(V=np.zeros((3, 3)), F=np.zeros((1, 3)))       # floats are not indices
    with pytest.raises(traitlets.TraitError, match="indexes vertex"):
        Model(V=np.zeros((3, 3)), F=[[0, 1, 5]])
    with pytest.raises(traitlets.TraitError, match="UV"):
        Model(V=np.zeros((3, 3)), F=[[0, 1, 2]], UV=np.zeros((2, 2)))


def test_undo_redo_clear_never_lose_the_drawing():
    sc = Scene()
    sc.add_stroke([[0, 0], [10, 0], [10, 10]])
    sc.add_stroke([[5, 5], [6, 6]], color="#ff0000")
    seen = []
    sc.observe(lambda c: seen.append(len(c["new"])), "strokes")
    sc.clear_strokes()
    assert sc.strokes == [] and sc.can_undo
    assert sc.undo() and len(sc.strokes) == 2
    assert sc.undo() and len(sc.strokes) == 1
    assert sc.redo() and sc.strokes[-1].color == "#ff0000"
    assert seen == [0, 2, 1, 2]
    sc.add_stroke([[1, 1], [2, 2]])
    assert not sc.can_redo                        # a new stroke ends the redo chain
    assert not Scene().undo() and not Scene().redo()


def test_remove_strokes_and_selection():
    sc = Scene()
    for i in range(3):
        sc.add_stroke([[i, 0], [i, 1]])
    sc.remove_strokes([0, 2])
    assert len(sc.strokes) == 1 and sc.strokes[0].points[0, 0] == 1
    m = Model(V=np.zeros((3, 3)), F=[[0, 1, 2]])
    sc.add_model(m)
    assert sc.selected is m
    with pytest.raises(traitlets.TraitError):
        sc.selection = 3
    sc.set_models([])
    assert sc.selection == -1 and sc.selected is None


def test_scene_validates_pen():
    sc = Scene()
    with pytest.raises(traitlets.TraitError):
        sc.tool = "spray"
    with pytest.raises(InvalidStrokeError):
        sc.pen_color = "blue"


def test_a_rejected_geometry_leaves_the_model_as_it_was():
    from creator_nb.errors import CreatorError, InvalidModelError
    m = Model(V=np.zeros((4, 3)), F=[[0, 1, 2], [1, 2, 3]], UV=np.zeros((4, 2)))
    with pytest.raises(InvalidModelError, match="indexes vertex 3") as info:
        m.V = np.zeros((2, 3))
    assert isinstance(info.value, CreatorError)
    assert m.V.shape == (4, 3)
    with pytest.raises(InvalidModelError, match="UV"):
        m.UV = np.zeros((3, 2))
    with pytest.raises(InvalidModelError, match="W has"):
        m.W = np.ones((3, 2))
    assert m.UV.shape == (4, 2) and m.W is None
    with pytest.raises(InvalidModelError):          # a bad set of arrays rolls back as a whole
        m.set_geometry(np.zeros((3, 3)), [[0, 1, 3]])
    assert m.V.shape == (4, 3) and m.F.shape == (2, 3)
    m.W = np.full((4, 2), 0.5)
    m.set_geometry(np.ones((3, 3)), [[0, 1, 2]], UV=np.zeros((3, 2)))
    assert m.V.shape == (3, 3) and m.W is None       # weights of other vertices are dropped


def test_stored_traits_are_declared_once():
    assert {"strokes", "models", "selection", "current_time", "fps", "clips", "ar",
            "drawing"} <= set(Scene.stored_traits())           # drawing: the photo segmentation, for merging
    assert "busy" not in Scene.stored_traits()
    assert Model.stored_traits()["texture"] == "png"


def test_time_and_frame():
    sc = Scene()
    sc.current_time = 1.5
    assert sc.current_frame == 36
    with pytest.raises(traitlets.TraitError):
        sc.current_time = -1
    with pytest.raises(traitlets.TraitError):
        sc.fps = 0
    assert sc.fps == 24.0


def test_removing_clips_keeps_the_playing_one_and_restoring_puts_them_back_in_place():
    from creator_nb.model.clip import Clip
    from creator_nb.pipelines.animate.playback import active_clip

    s = Scene()
    a, b, c = Clip(name="a"), Clip(name="b"), Clip(name="c")
    s.clips = [a, {"old": "dict"}, b, c]
    s.clip_index = 2                               # c plays (among the Clip objects)
    removed = s.remove_clips([a, b])
    assert [getattr(x, "name", x) for x in s.clips] == [{"old": "dict"}, "c"] and active_clip(s) is c
    assert removed == [(0, a), (2, b)]
    assert s.remove_clips([a]) == [] and active_clip(s) is c     # not in the scene: nothing
    s.remove_clips([c])
    assert s.clip_index == 0 and active_clip(s) is None
    s.restore_clips(removed + [(3, c)], clip_index=2)
    assert s.clips[0] is a and s.clips[2] is b and s.clips[3] is c and active_clip(s) is c
    s.restore_clips(removed)                       # those in the scene are not added twice
    assert len(s.clips) == 4
