"""Reading the text files a user hands gaitstack (manifests, robot.toml): UTF-8 or a clear refusal.

TOML is UTF-8 by its specification, so other encodings are refused rather than guessed; the error
names the encoding (from its byte-order mark), the line and byte of an invalid sequence, or says the
file is binary, and how to convert it.
"""

from __future__ import annotations

import codecs
from pathlib import Path

from gaitstack.errors import GaitstackError

_BOMS = (
    (codecs.BOM_UTF32_LE, "UTF-32"),
    (codecs.BOM_UTF32_BE, "UTF-32"),
    (codecs.BOM_UTF16_LE, "UTF-16"),
    (codecs.BOM_UTF16_BE, "UTF-16"),
)


def read_utf8(path: Path | str, what: str = "file") -> str:
    """The text of ``path``, decoded as UTF-8 (a UTF-8 byte-order mark is dropped).

    Raises GaitstackError for a UTF-16/32 file, a binary file (NUL bytes) and invalid UTF-8, naming
    the line and column of the first bad byte.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise GaitstackError(f"cannot read the {what}: {exc.strerror or exc}", where=str(path)) from None
    for bom, encoding in _BOMS:
        if data.startswith(bom):
            raise GaitstackError(
                f"the {what} is {encoding} text; gaitstack reads UTF-8 (TOML's encoding)",
                where=str(path),
                fix=f"Re-save it as UTF-8, for example: iconv -f {encoding} -t UTF-8 '{path.name}' > fixed.toml",
            )
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8) :]
    if b"\x00" in data[:8192]:
        raise GaitstackError(
            f"the {what} is a binary file (it holds NUL bytes), not text", where=str(path), fix="Name the TOML file"
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise GaitstackError(
            f"the {what} is not UTF-8: byte 0x{data[exc.start]:02x} at line {line}, column {column} "
            "(Latin-1 or another legacy encoding?)",
            where=f"{path}:{line}",
            fix=f"Re-save it as UTF-8, for example: iconv -f LATIN1 -t UTF-8 '{path.name}' > fixed.toml",
        ) from None
