"""Errors raised by creator_nb.

Every error a user can cause derives from :class:`CreatorError`. Each carries a
``hint`` saying what to do about it, and, where it makes sense, a ``where``
location in the input's own coordinates (canvas or image pixels), so that the
user interface can point at the problem instead of showing a traceback.
"""
from __future__ import annotations

from traitlets import TraitError

__all__ = [
    "CreatorError",
    "SketchError",
    "EmptySketchError",
    "InvalidStrokeError",
    "DegenerateStrokeError",
    "OpenStrokeError",
    "SelfCrossingError",
    "DisconnectedShapesError",
    "ModelingError",
    "SceneFileError",
    "ImageError",
    "SegmentationError",
    "OpenOutlineError",
    "StudyDataError",
    "InvalidModelError",
    "PhotoARError",
    "OptionError",
    "RenderError",
    "MeshFileError",
    "DeformationError",
    "PlannerError",
    "RigError",
    "RigWarning",
    "AnimationError",
    "MotionFileError",
    "ExportError",
    "RemakeError",
    "ClipTargetError",
    "SelectionError",
    "BatchError",
]


class CreatorError(Exception):
    """Base class of every error creator_nb raises on bad input.

    Parameters
    ----------
    message : str
        What is wrong, in words a student understands.
    hint : str, optional
        What to do about it.
    where : tuple of float, optional
        ``(x, y)`` location of the problem in the input's pixel frame.
    """

    def __init__(self, message: str, hint: str = "", where=None):
        self.message = message
        self.hint = hint
        self.where = None if where is None else tuple(float(c) for c in where)
        text = message if not hint else f"{message} {hint}"
        super().__init__(text)

    def user_message(self) -> str:
        """Message and hint as one line, for a status bar."""
        return str(self)


class SketchError(CreatorError):
    """The strokes do not describe a shape that can be inflated."""


class EmptySketchError(SketchError):
    """There are no strokes (or none that draw an outline)."""


class InvalidStrokeError(SketchError):
    """A stroke's points are not finite (k, 2) numbers."""


class DegenerateStrokeError(SketchError):
    """A stroke is a dot, a couple of points, or a straight line: it encloses no area."""


class OpenStrokeError(SketchError):
    """A stroke's ends are too far apart to close it automatically."""


class SelfCrossingError(SketchError):
    """A stroke crosses itself and makes several separate loops (a figure-eight)."""


class DisconnectedShapesError(SketchError):
    """The strokes make several separate shapes."""


class ModelingError(CreatorError):
    """A step of the modeling pipeline failed on input that passed the checks."""


class SceneFileError(CreatorError):
    """A scene file cannot be read or written."""


class ImageError(CreatorError):
    """An image cannot be read, or is not usable as a drawing."""


class SegmentationError(CreatorError):
    """A drawing's outlines cannot be segmented into closed regions."""


class OpenOutlineError(SegmentationError):
    """A drawn outline has a gap too wide to close safely; ``where`` is the gap, in the input's pixels."""


class StudyDataError(CreatorError):
    """Questionnaire data is invalid (names the rows and columns at fault)."""


class InvalidModelError(CreatorError, TraitError):
    """A model's arrays do not fit together (F indexes a missing vertex, UV or W rows differ from V).

    Also a :class:`traitlets.TraitError`, so ``hold_trait_notifications`` rolls
    the rejected assignment back and the model stays as it was.
    """


class PhotoARError(CreatorError):
    """A photo cannot be used to place models in it: no depth, no plane, bad clicks, a
    depth map of another size, or a placement behind the camera or off the plane."""
class OptionError(ModelingError):
    """An option of a pipeline function has the wrong type or is out of its range.

    ``argument`` names the option at fault. A :class:`ModelingError`, so code
    that caught those for a bad option still does.
    """

    def __init__(self, message: str, hint: str = "", where=None, argument: str = ""):
        super().__init__(message, hint, where)
        self.argument = argument
class RigError(CreatorError, TraitError):
    """A skeleton, pose or set of template joints is not usable (cycle, no root, zero-length bone...).

    Also a :class:`traitlets.TraitError`, so a rejected assignment rolls back.
    """


class RigWarning(UserWarning):
    """Rigging went ahead but something deserves a look (a joint outside the model, an unreached island)."""


class MeshFileError(CreatorError):
    """A mesh file cannot be read, or holds no usable triangle mesh (empty, a point cloud)."""


class DeformationError(CreatorError):
    """Handles or a mesh that an as-rigid-as-possible deformation cannot use."""


class PlannerError(CreatorError):
    """A prompt cannot be turned into an animation plan (unknown body part, a bad answer)."""


class AnimationError(CreatorError):
    """A clip, key, motion or motion path is not usable (no keys, a path with a loop...)."""


class MotionFileError(AnimationError):
    """A motion file (BVH, CSV trajectory, retarget config) cannot be read; names the line."""


class ExportError(CreatorError):
    """A scene cannot be exported (unwritable place, nothing to export)."""


class RenderError(CreatorError):
    """A static picture of models cannot be made with the options given."""


class RemakeError(CreatorError):
    """Make 3D cannot be undone (the model it made is gone)."""


class ClipTargetError(AnimationError, TraitError):
    """A clip cannot be bound to a model: no model, or several, fit it; a rejected
    assignment leaves the scene's clips as they were."""
class SelectionError(CreatorError):
    """A selection on the screen (a lasso) that selects nothing: too few points, no area."""


class BatchError(CreatorError):
    """A batch run cannot start: no inputs, outputs that would collide, an output folder that
    cannot be written, a scheduler that does not answer, options that do not fit together."""
