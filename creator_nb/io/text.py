"""Text files from anywhere: decoded by their byte-order mark, refused when they are not text.

Motion, rig and trajectory files come from many tools: UTF-8 (with or without a byte-order
mark), UTF-16 from Windows exporters, Latin-1 from old ones, and sometimes a binary file given
the wrong name. :func:`read_text` decodes the first three and names what went wrong for the rest,
before any parser sees mojibake.
"""
from __future__ import annotations

import codecs
from pathlib import Path

__all__ = ["read_text", "decode_text", "MAX_TEXT_BYTES"]

#: Largest text file read (bytes): the longest motion captures are tens of megabytes.
MAX_TEXT_BYTES = 512 * 2**20

_BOMS = ((codecs.BOM_UTF32_LE, "utf-32-le"), (codecs.BOM_UTF32_BE, "utf-32-be"),
         (codecs.BOM_UTF8, "utf-8"), (codecs.BOM_UTF16_LE, "utf-16-le"), (codecs.BOM_UTF16_BE, "utf-16-be"))


def _utf16_without_bom(data: bytes) -> str | None:
    """``'utf-16-le'``/``'utf-16-be'`` when most odd (even) bytes of ASCII-range text are zero."""
    sample = data[:4096]
    if len(sample) < 4:
        return None
    even, odd = sample[0::2], sample[1::2]
    if odd.count(0) > 0.9 * len(odd) and even.count(0) < 0.1 * len(even):
        return "utf-16-le"
    if even.count(0) > 0.9 * len(even) and odd.count(0) < 0.1 * len(odd):
        return "utf-16-be"
    return None


def decode_text(data: bytes, name: str, what: str, error) -> str:
    """Decode ``data`` (the bytes of ``name``, ``what`` it should be) to text, or raise ``error``.

    Parameters
    ----------
    data : bytes
    name : str
        The file's name, for messages.
    what : str
        What the file should be ("a BVH file"), for messages.
    error : type
        A :class:`~creator_nb.errors.CreatorError` subclass taking ``(message, hint)``.

    Returns
    -------
    str
        The text, without a byte-order mark.
    """
    for bom, enc in _BOMS:
        if data.startswith(bom):
            try:
                return data[len(bom):].decode(enc)
            except UnicodeDecodeError as exc:
                raise error(f"{name} starts as {enc.upper()} text but byte {exc.start + len(bom)} is not "
                            f"{enc.upper()}.", f"Save it again as UTF-8 text; it should be {what}.") from None
    enc = _utf16_without_bom(data)
    if enc:
        try:
            return data.decode(enc)
        except UnicodeDecodeError:
            pass
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        first_bad = exc.start
    nul = data.find(b"\0")
    controls = sum(data[:65536].count(bytes([c])) for c in (*range(0, 9), 11, 12, *range(14, 32), 127))
    if nul >= 0 or controls > 0.01 * min(len(data), 65536):
        at = nul if nul >= 0 else first_bad
        raise error(f"{name} is not a text file (binary data at byte {at}); {what} is text.",
                    f"Choose {what}; this one may be another kind of file with the wrong name.")
    # 8-bit text that is not UTF-8: Latin-1 keeps every byte and the keywords are ASCII
    return data.decode("latin-1")


def read_text(path, what: str, error, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """Read and decode a text file (see :func:`decode_text`); ``error`` for a missing, huge or binary file."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise error(f"{path.name} is {size / 2**20:.0f} MiB; {what} larger than "
                        f"{max_bytes / 2**20:.0f} MiB is not read.", "Cut the file into shorter parts.")
        data = path.read_bytes()
    except OSError as exc:
        raise error(f"Cannot read {path}: {exc.strerror or exc}.", "Check the file name.") from None
    return decode_text(data, path.name, what, error)
