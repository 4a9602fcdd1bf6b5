"""Pictures that explain themselves: a title, a legend, a scale bar, and the same words in the
PNG's text chunks (Pillow only).

:func:`framed` puts a drawing (a room, a trace) under a title line and above a legend with
one swatch per colour and a scale bar in metres; :func:`png_text` writes ``Software``,
``Title``, ``Legend`` (one ``label: what it means`` per line), ``Scale`` and ``Units`` as PNG
text, so a program (or a test) can read what a picture shows without looking at it;
:func:`save_png` writes the picture atomically through :mod:`gpvac.outputs`.
"""

from __future__ import annotations

from pathlib import Path

from gpvac import __version__
from gpvac.errors import GpvacError, OutputError
from gpvac.outputs import write_with

SOFTWARE = f"gpvac {__version__}"
TEXT = (30, 30, 30)
PAPER = (255, 255, 255)
EDGE = (150, 150, 150)
#: Swatch shapes a legend item may have.
SHAPES = ("box", "line", "dot", "triangle")


def font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def nice_length(most: float) -> float:
    """The longest of 1, 2, 5 x 10^k that is at most ``most`` (a scale bar's length)."""
    import math

    if most <= 0:
        return 0.0
    k = math.floor(math.log10(most))
    for m in (5, 2, 1):
        if m * 10 ** k <= most:
            return m * 10 ** k
    return 10 ** k  # pragma: no cover


def _swatch(draw, shape: str, colour, x: float, y: float, s: int = 12) -> None:
    if shape == "line":
        draw.line([(x, y + s / 2), (x + 2 * s, y + s / 2)], fill=colour, width=3)
    elif shape == "dot":
        draw.ellipse([x + s / 2 - 4, y + s / 2 - 4, x + s / 2 + 4, y + s / 2 + 4], fill=colour)
    elif shape == "triangle":
        draw.polygon([(x, y + s), (x + s, y + s), (x + s / 2, y)], fill=colour)
    else:
        draw.rectangle([x, y, x + s, y + s], fill=colour, outline=EDGE)


def framed(img, title: str, legend, *, metres_per_px: float | None = None):
    """``img`` with ``title`` above and, below, ``legend`` (``(shape, colour, label)`` items)
    and, when ``metres_per_px`` is given, a scale bar; a new image."""
    from PIL import Image, ImageDraw

    small, big = font(11), font(13)
    width = max(img.width, 420)
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    items = []
    for shape, colour, label in legend:
        w = (24 if shape == "line" else 12) + 6 + int(probe.textlength(label, font=small)) + 16
        items.append((shape, colour, label, w))
    rows, row, used = [], [], 0
    for item in items:
        if row and used + item[3] > width - 16:
            rows.append(row)
            row, used = [], 0
        row.append(item)
        used += item[3]
    if row:
        rows.append(row)
    head, line_h = 26, 18
    foot = 10 + line_h * len(rows) + (24 if metres_per_px else 0)
    out = Image.new("RGB", (width, head + img.height + foot), PAPER)
    out.paste(img, ((width - img.width) // 2, head))
    draw = ImageDraw.Draw(out)
    draw.text((width / 2, head / 2), title, fill=TEXT, font=big, anchor="mm")
    y = head + img.height + 8
    for row in rows:
        x = 8
        for shape, colour, label, w in row:
            _swatch(draw, shape, colour, x, y)
            sw = 24 if shape == "line" else 12
            draw.text((x + sw + 6, y + 6), label, fill=TEXT, font=small, anchor="lm")
            x += w
        y += line_h
    if metres_per_px:
        metres = nice_length(img.width / 3 * metres_per_px)
        bar = metres / metres_per_px
        y += 6
        draw.line([(8, y + 6), (8 + bar, y + 6)], fill=TEXT, width=3)
        draw.line([(8, y), (8, y + 12)], fill=TEXT, width=1)
        draw.line([(8 + bar, y), (8 + bar, y + 12)], fill=TEXT, width=1)
        shown = f"{metres:g} m" if metres >= 1 else f"{metres * 100:g} cm"
        draw.text((16 + bar, y + 6), f"{shown}  (scale: {1 / metres_per_px:.1f} px per m)", fill=TEXT,
                  font=small, anchor="lm")
    return out


def png_text(title: str, legend, *, scale: str = "", units: str = ""):
    """A Pillow ``PngInfo`` with the picture's words: Software, Title, Legend, Scale, Units."""
    from PIL.PngImagePlugin import PngInfo

    info = PngInfo()
    info.add_text("Software", SOFTWARE)
    info.add_text("Title", title)
    info.add_text("Legend", "\n".join(label for *_, label in legend))
    if scale:
        info.add_text("Scale", scale)
    if units:
        info.add_text("Units", units)
    return info


def save_png(img, path: str | Path, info, what: str = "picture", error: type[GpvacError] = OutputError) -> Path:
    """Write ``img`` with ``info`` to ``path`` as PNG, atomically (never through a link)."""
    return write_with(path, lambda tmp: img.save(tmp, format="PNG", pnginfo=info), what, error)
