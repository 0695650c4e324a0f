"""Keyframe images, kept out of the database under the data folder.

An inline keyframe is decoded and checked (type, size, pixel count, a full decode) before
anything is stored; a bad one is a 422 and leaves no trace. Files are named by their SHA-256,
written to a temporary name of their own, synced and renamed, so a reader never sees half a
file and the same image sent twice (or by two threads at once) is stored once. A keyframe
given by URI is kept as a reference only.

The database counts the experiences that refer to each file; files nobody refers to are
removed by service.operations.keyframes, which is also where the rules for doing that
safely next to concurrent writers are.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import io
import os
import re
import shutil
import tempfile
import time
import warnings
from collections.abc import Iterator, Mapping
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from PIL import Image, UnidentifiedImageError

from service.errors import Invalid

MEDIA_TYPES = {"PNG": "image/png", "JPEG": "image/jpeg", "WEBP": "image/webp"}
# Only these decoders ever see a robot's bytes; Pillow's other formats are never tried.
FORMATS = tuple(MEDIA_TYPES)
EXTENSIONS = {"image/png": "png", "image/jpeg": "jpg", "image/webp": "webp"}
_NAME = re.compile(r"^[0-9a-f]{64}\.(?:png|jpg|webp)$")
_REF = re.compile(r"^(?P<space>[0-9]+)/(?P<name>[0-9a-f]{64}\.(?:png|jpg|webp))$")
_TEMPORARY = ".tmp"


def name_of(ref: str) -> str | None:
    """The file name in a reference (``<space id>/<name>``), or None if it is not one."""
    found = _REF.match(ref)
    return found.group("name") if found else None


@dataclass(frozen=True, slots=True)
class Checked:
    """A decoded, verified inline keyframe, not yet stored."""

    role: str
    media_type: str
    data: bytes
    width: int
    height: int

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.data).hexdigest()

    @property
    def file_name(self) -> str:
        """Named by content: the same image is one file per space."""
        return f"{self.sha256}.{EXTENSIONS[self.media_type]}"


@dataclass(frozen=True, slots=True)
class KeyframeStore:
    root: Path
    max_bytes: int = 512 * 1024
    max_pixels: int = 4096 * 4096

    def check(self, frame: Mapping[str, Any], where: str) -> Checked:
        """Decode and verify one inline keyframe, or raise a 422 saying what is wrong."""
        try:
            data = base64.b64decode(str(frame["data"]), validate=True)
        except (binascii.Error, ValueError) as error:
            raise Invalid(f"{where}.data: not valid base64") from error
        if len(data) > self.max_bytes:
            raise Invalid(f"{where}.data: {len(data)} bytes; a keyframe may have {self.max_bytes}")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", Image.DecompressionBombWarning)
                with Image.open(io.BytesIO(data), formats=FORMATS) as probe:
                    kind, (width, height) = probe.format, probe.size
                    if width * height > self.max_pixels:
                        raise Invalid(f"{where}.data: {width}x{height} pixels is too many")
                    probe.verify()
                with Image.open(io.BytesIO(data), formats=FORMATS) as image:
                    image.load()  # verify() does not decode the pixels; this does
        except Invalid:
            raise
        except UnidentifiedImageError as error:
            raise Invalid(f"{where}.data: not a decodable PNG, JPEG or WebP image") from error
        except Exception as error:  # Pillow raises many kinds for a broken file
            raise Invalid(
                f"{where}.data: not a decodable image ({type(error).__name__})"
            ) from error
        media_type = MEDIA_TYPES.get(kind or "")
        if media_type is None:
            raise Invalid(f"{where}.data: {kind} images are not accepted; use PNG, JPEG or WebP")
        declared = frame.get("media_type")
        if declared is not None and declared != media_type:
            raise Invalid(f"{where}.media_type: says {declared} but the data is {media_type}")
        return Checked(str(frame.get("role", "frame")), media_type, data, width, height)

    def save(self, space_id: int, checked: Checked) -> str:
        """Store the image once and give its reference (``<space id>/<sha256>.<ext>``).

        A file already there is touched instead: the sweep leaves files used lately alone,
        however old they are."""
        ref = f"{space_id}/{checked.file_name}"
        path = self.root / ref
        try:
            os.utime(path)
            return ref
        except FileNotFoundError:
            pass
        path.parent.mkdir(parents=True, exist_ok=True)
        # A name of its own: two writers of the same image must not share one temporary file.
        handle, temporary = tempfile.mkstemp(
            dir=path.parent, prefix=f".{path.name}.", suffix=_TEMPORARY
        )
        try:
            with os.fdopen(handle, "wb") as out:
                out.write(checked.data)
                out.flush()
                os.fsync(out.fileno())
            os.replace(temporary, path)
        except BaseException:
            with suppress(FileNotFoundError):
                os.unlink(temporary)
            raise
        return ref

    def remove(self, space_id: int, name: str) -> None:
        if _NAME.match(name) is not None:
            with suppress(FileNotFoundError):
                (self.root / str(space_id) / name).unlink()

    def drop_space(self, space_id: int) -> None:
        """Every file of a deleted space (its id is never given to another)."""
        shutil.rmtree(self.root / str(space_id), ignore_errors=True)

    def spaces(self) -> list[int]:
        """The spaces that have a folder here."""
        if not self.root.is_dir():
            return []
        return sorted(int(p.name) for p in self.root.iterdir() if p.name.isdigit() and p.is_dir())

    def idle(self, space_id: int, seconds: float) -> Iterator[str]:
        """Names of the space's files untouched for ``seconds``; temporary files that old are
        left from a crash and are removed on the way."""
        folder = self.root / str(space_id)
        cutoff = time.time() - seconds
        with suppress(FileNotFoundError):
            for entry in os.scandir(folder):
                try:
                    if entry.stat().st_mtime > cutoff:
                        continue
                except FileNotFoundError:
                    continue
                if _NAME.match(entry.name):
                    yield entry.name
                elif entry.name.startswith(".") and entry.name.endswith(_TEMPORARY):
                    with suppress(FileNotFoundError):
                        os.unlink(entry.path)

    def path(self, ref: str) -> Path | None:
        """The file of a reference, or None for anything that is not one of ours."""
        if _REF.match(ref) is None:
            return None
        path = self.root / ref
        return path if path.is_file() else None

    def load(self, ref: str) -> tuple[str, bytes] | None:
        path = self.path(ref)
        if path is None:
            return None
        extension = path.suffix.lstrip(".")
        media_type = next(m for m, e in EXTENSIONS.items() if e == extension)
        return media_type, path.read_bytes()
