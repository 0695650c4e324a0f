"""Small real images for keyframe tests, made with Pillow."""

from __future__ import annotations

import base64
import hashlib
import io

from PIL import Image


def png_bytes(seed: int = 0, size: tuple[int, int] = (8, 6), kind: str = "PNG") -> bytes:
    image = Image.new("RGB", size, ((seed * 37) % 256, (seed * 91) % 256, (seed * 13) % 256))
    buffer = io.BytesIO()
    image.save(buffer, format=kind)
    return buffer.getvalue()


def png_base64(seed: int = 0, size: tuple[int, int] = (8, 6), kind: str = "PNG") -> str:
    return base64.b64encode(png_bytes(seed, size, kind)).decode()


def keyframe_name(data: str, extension: str = "png") -> str:
    return f"{hashlib.sha256(base64.b64decode(data)).hexdigest()}.{extension}"


def noise_base64(size: tuple[int, int], seed: int = 0) -> str:
    """An image that does not compress: its encoded size grows with its pixel count."""
    import random

    pixels = random.Random(seed).randbytes(size[0] * size[1] * 3)
    buffer = io.BytesIO()
    Image.frombytes("RGB", size, pixels).save(buffer, format="PNG")
    return base64.b64encode(buffer.getvalue()).decode()
