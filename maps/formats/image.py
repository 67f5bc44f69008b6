"""Occupancy images (PNG, PGM and anything else Pillow reads): one pixel per cell, dark = blocked.

A pixel is blocked when its grey level, as a fraction of white, is below `threshold`: 8-bit images
go through Pillow's conversion to greyscale "L" (0..255); 16-bit greyscale PNG/PGM (Pillow modes
"I;16" and "I") are read as 0..65535, since Pillow's own conversion to "L" would clip every level
above 255 to white. Fully transparent pixels count as free. Written images are 8-bit greyscale:
blocked 0, free 255.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from antbench.maps.errors import MapError, MapFormatError
from antbench.maps.grid import GridMap, MotionModel

WRITABLE = {".png": "PNG", ".pgm": "PPM"}


def read_image(
    path: str | os.PathLike[str], *, threshold: float = 0.5, motion: MotionModel | None = None
) -> GridMap:
    """Read an occupancy image; blocked where grey < `threshold` (in (0, 1]) times white."""
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    if not (0.0 < threshold <= 1.0):
        raise MapError(f"image threshold must be in (0, 1], got {threshold!r}")
    try:
        with warnings.catch_warnings():
            # Pillow warns above MAX_IMAGE_PIXELS and raises at twice that: both refuse the map
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            image = Image.open(path)
        with image:
            with warnings.catch_warnings():
                warnings.simplefilter("error", Image.DecompressionBombWarning)
                image.load()
            grey = _grey_fraction(path, image)
            has_alpha = image.mode in ("RGBA", "LA", "PA") or "transparency" in image.info
            alpha = np.asarray(image.convert("RGBA"))[..., 3] if has_alpha else None
    except FileNotFoundError:
        raise MapFormatError(path, None, "no such file") from None
    except IsADirectoryError:
        raise MapFormatError(path, None, "is a directory, not a file") from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as error:
        raise MapFormatError(
            path,
            None,
            f"the image is too large to read safely ({error}); a map image may have at most "
            f"{Image.MAX_IMAGE_PIXELS} pixels (Pillow's decompression-bomb limit)",
        ) from None
    except MemoryError:
        raise MapFormatError(path, None, "the image does not fit in memory") from None
    except (UnidentifiedImageError, OSError, SyntaxError) as error:
        raise MapFormatError(path, None, f"not a readable PNG/PGM image ({error})") from None
    blocked = grey < threshold
    if alpha is not None:
        blocked &= alpha > 0
    return GridMap(blocked, name=path.stem, motion=motion)


def _grey_fraction(path: Path, image) -> np.ndarray:
    """Grey level of every pixel as a fraction of white, 0.0 (black) to 1.0 (white)."""
    if image.mode.startswith("I"):  # 16-bit greyscale
        levels = np.asarray(image, dtype=np.float64)
        if levels.size and (levels.min() < 0 or levels.max() > 65535):
            raise MapFormatError(path, None, "integer image levels outside 0..65535")
        return levels / 65535.0
    if image.mode == "F":
        raise MapFormatError(path, None, "floating-point images are not supported; save as 8-bit")
    return np.asarray(image.convert("L"), dtype=np.float64) / 255.0


def write_image(path: str | os.PathLike[str], grid: GridMap) -> Path:
    """Write the grid as an 8-bit greyscale PNG or PGM (by extension): blocked black, free white."""
    from PIL import Image

    path = Path(path)
    kind = WRITABLE.get(path.suffix.lower())
    if kind is None:
        raise MapError(f"{path}: cannot write images of type {path.suffix!r}; use .png or .pgm")
    pixels = np.where(grid.blocked, 0, 255).astype(np.uint8)
    Image.fromarray(pixels).save(path, format=kind)
    return path
