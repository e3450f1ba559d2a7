"""What a scene file stores, declared once: a tag on the trait.

A trait tagged ``.tag(stored=True)`` on a :class:`Stored` subclass is written
by scene files and read back; nothing else is. ``.tag(stored="png")`` stores a
``(h, w, 4) uint8`` array as a lossless PNG instead of raw bytes. Values are
stored recursively: a stored trait may hold numbers, strings, booleans, None,
numpy arrays, lists, tuples and dicts with string keys of these, other
:class:`Stored` objects, and values of the few plain types registered with
:func:`register_value` (such as :class:`~creator_nb.model.scene.Stroke`).

Every subclass of :class:`Stored` registers itself by name when its module is
imported (a file also names the module, which the reader imports only when it
belongs to ``creator_nb``), so :mod:`creator_nb.model.archive`
needs no code for a new kind of object: declare the class with tagged traits
and hold it in a stored trait of the scene or of a model.

>>> class Marker(Stored):                      # doctest: +SKIP
...     position = Array(shape=(3,)).tag(stored=True)
...     label = Unicode().tag(stored=True)
"""
from __future__ import annotations

from typing import Callable

import traitlets

__all__ = ["Stored", "stored_class", "register_value", "value_codec", "value_codec_for"]

_CLASSES: dict[str, type] = {}
_VALUES: dict[str, tuple[type, Callable, Callable]] = {}


class Stored(traitlets.HasTraits):
    """Base class of everything a scene file keeps.

    Subclasses list what they store by tagging traits ``stored=True`` (or
    ``stored="png"`` for RGBA images); :meth:`stored_traits` derives the list.
    """

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        key = cls.__name__
        other = _CLASSES.get(key)
        if other is not None and other.__module__ != cls.__module__:
            raise TypeError(f"two stored classes named {key!r}: {other.__module__} and {cls.__module__}")
        _CLASSES[key] = cls

    @classmethod
    def stored_traits(cls) -> dict[str, str | bool]:
        """``{trait name: True or 'png'}`` for every trait a scene file stores, sorted by name."""
        return {name: trait.metadata["stored"] for name, trait in cls.class_traits().items()
                if trait.metadata.get("stored")}

    def stored_state(self) -> dict:
        """The stored traits' current values (not copied)."""
        return {name: getattr(self, name) for name in self.stored_traits()}

    def set_stored_state(self, state: dict) -> None:
        """Assign stored traits from ``state`` at once (validated together; unknown keys ignored)."""
        names = self.stored_traits()
        with self.hold_trait_notifications():
            for name, value in state.items():
                if name in names:
                    setattr(self, name, value)


def stored_class(name: str) -> type | None:
    """The :class:`Stored` subclass registered as ``name`` (None when unknown)."""
    return _CLASSES.get(name)


def register_value(name: str, cls: type, encode: Callable, decode: Callable) -> None:
    """Let scene files store plain (non-traitlets) values of type ``cls``.

    Parameters
    ----------
    name : str
        The tag written in files; never change it once files exist.
    cls : type
    encode : callable
        ``encode(obj) -> dict`` of storable values (arrays allowed).
    decode : callable
        ``decode(dict) -> obj``, the inverse.
    """
    _VALUES[name] = (cls, encode, decode)


def value_codec(name: str):
    """``(cls, encode, decode)`` registered as ``name``, or None."""
    return _VALUES.get(name)


def value_codec_for(obj) -> tuple[str, Callable] | None:
    """``(name, encode)`` for a value of a registered plain type, or None."""
    for name, (cls, encode, _) in _VALUES.items():
        if type(obj) is cls:
            return name, encode
    return None
