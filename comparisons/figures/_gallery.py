"""README gallery: a few report figures as small PNGs under ``docs/``.

``centroid-fe report --gallery docs/`` builds the report and writes every
figure a section marked with ``Figure.gallery = "<name>"`` to ``docs/<name>.png``
at about 100 dpi, palette-quantised so that each stays under
:data:`MAX_BYTES`. Regenerate them all with that one command.
"""

from __future__ import annotations

import io
import logging
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["MAX_BYTES", "DPI", "write_gallery", "png_bytes"]

log = logging.getLogger(__name__)

#: Size limit of one gallery image.
MAX_BYTES = 150_000
#: Resolution of the gallery images.
DPI = 100


def png_bytes(fig: Any, *, dpi: int = DPI, colors: int = 128) -> bytes:
    """The figure as a palette PNG (lossless for line art, small for smooth fields)."""
    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, facecolor="white")
    img = Image.open(io.BytesIO(buf.getvalue())).convert("RGB")
    pal = img.quantize(colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out = io.BytesIO()
    pal.save(out, format="PNG", optimize=True)
    return out.getvalue()


def write_gallery(sections: Sequence[Any], folder: str | Path) -> list[Path]:
    """Write the gallery figures of ``sections`` as ``folder/<name>.png`` (atomically).

    Images that come out larger than :data:`MAX_BYTES` are redrawn at a lower
    resolution until they fit.

    Returns
    -------
    list of Path
        The files written.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for sec in sections:
        for f in sec.figures:
            if not f.gallery:
                continue
            dpi, data = DPI, png_bytes(f.fig)
            while len(data) > MAX_BYTES and dpi > 50:
                dpi -= 10
                data = png_bytes(f.fig, dpi=dpi, colors=64)
            path = folder / f"{f.gallery}.png"
            fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".png", dir=folder)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(tmp, 0o666 & ~mask)
            os.replace(tmp, path)
            log.info("gallery: %s (%d bytes, %d dpi)", path, len(data), dpi)
            written.append(path)
    return written
