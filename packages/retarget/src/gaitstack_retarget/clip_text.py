"""Reading a motion file's text as files in the wild are written.

UTF-8 (a byte-order mark dropped), else Latin-1 (capture software writes operator names and comments
in legacy encodings; every byte decodes, so the parser then meets the text itself); UTF-16 files
(with their byte-order mark) are decoded as such; a file with NUL bytes is binary and refused.
Windows line ends and a missing final newline need nothing: ``str.splitlines`` handles both.
"""

from __future__ import annotations

import codecs
from pathlib import Path

from gaitstack import GaitstackError


def read_clip_text(path: Path | str) -> str:
    path = Path(path)
    data = path.read_bytes()
    if data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        return data.decode("utf-16")
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8) :]
    if b"\x00" in data[:4096]:
        raise GaitstackError(
            "a binary file, not a motion text file (it holds NUL bytes)",
            where=str(path),
            fix="Name the .bvh / .asf / .amc / DeepMimic .txt file",
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")
