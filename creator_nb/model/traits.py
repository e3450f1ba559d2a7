"""Validated numpy array traits for the scene model.

The scene is the boundary where user data enters the package, so arrays are
checked here once (shape, dtype, finiteness) and stored read-only: an
algorithm can trust what it reads, and nobody can change an array in place
behind the observers' backs (assign a new array instead).
"""
from __future__ import annotations

import numpy as np
import traitlets


class Array(traitlets.TraitType):
    """A numpy array trait with shape and dtype validation.

    Parameters
    ----------
    dtype : numpy dtype
        The stored dtype. Values are cast with ``same_kind`` casting
        (ints to floats are fine, floats to ints are refused).
    shape : tuple of (int or None)
        Expected shape; ``None`` matches any length on that axis.
    allow_none : bool
        Whether ``None`` is a valid value.
    finite : bool
        Refuse NaN and infinity (float arrays only).
    """

    info_text = "a numpy array"

    def __init__(self, default_value=None, *, dtype=np.float64, shape=None,
                 allow_none=True, finite=True, **kwargs):
        self.dtype = np.dtype(dtype)
        self.shape = shape
        self.finite = finite
        super().__init__(default_value=default_value, allow_none=allow_none, **kwargs)

    def set(self, obj, value):
        # Like TraitType.set, but never compares arrays element by element
        # (``None == array`` alone costs milliseconds on a 50k-vertex mesh):
        # any newly assigned array notifies.
        new_value = self._validate(obj, value)
        old_value = obj._trait_values.get(self.name, self.default_value)
        obj._trait_values[self.name] = new_value
        if old_value is not new_value:
            obj._notify_trait(self.name, old_value, new_value)

    def _shape_text(self):
        if self.shape is None:
            return "any shape"
        return "(" + ", ".join("k" if s is None else str(s) for s in self.shape) + ")"

    def validate(self, obj, value):
        if value is None:
            if self.allow_none:
                return None
            self.error(obj, value)
        name = self.name or "array"
        try:
            arr = np.asarray(value)
        except Exception as exc:  # ragged lists and the like
            raise traitlets.TraitError(
                f"{name} must be an array of shape {self._shape_text()}: {exc}") from None
        if arr.dtype == object:
            raise traitlets.TraitError(
                f"{name} must be a numeric array of shape {self._shape_text()}, "
                "not a ragged or mixed list")
        if not np.can_cast(arr.dtype, self.dtype, casting="same_kind"):
            raise traitlets.TraitError(
                f"{name} must hold {self.dtype} values, got {arr.dtype}")
        if self.shape is not None:
            if arr.ndim != len(self.shape) or any(
                    s is not None and s != a for s, a in zip(self.shape, arr.shape)):
                raise traitlets.TraitError(
                    f"{name} must have shape {self._shape_text()}, got {arr.shape}")
        arr = np.array(arr, dtype=self.dtype, copy=True)
        if self.finite and arr.dtype.kind == "f" and not np.isfinite(arr).all():
            bad = np.argwhere(~np.isfinite(arr))[:3].tolist()
            raise traitlets.TraitError(
                f"{name} has NaN or infinite values (first at index {bad})")
        arr.flags.writeable = False
        return arr
