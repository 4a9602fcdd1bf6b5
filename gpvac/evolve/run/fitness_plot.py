"""fitness.png with Pillow: best, mean and best-so-far fitness over the generations.

Pillow is already loaded for the route pictures; matplotlib's import alone took longer than
the rest of a run's report, so the end of every run paid it for one line chart.
"""

from __future__ import annotations

import math
from pathlib import Path

WIDTH, HEIGHT = 640, 400
LEFT, RIGHT, TOP, BOTTOM = 70, 20, 36, 50
BLUE, ORANGE, GREEN, PURPLE = (31, 119, 180), (255, 127, 14), (44, 160, 44), (140, 40, 170)
GRID, AXIS, TEXT = (225, 225, 225), (60, 60, 60), (20, 20, 20)


def nice_ticks(low: float, high: float, most: int = 7) -> list[float]:
    """Round tick values covering [low, high], at most ``most`` of them (steps 1, 2, 5 x 10^k)."""
    if not math.isfinite(low) or not math.isfinite(high):
        return [0.0]
    if high <= low:
        low, high = low - 0.5, high + 0.5
    raw = (high - low) / max(1, most - 1)
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw)
    first = math.floor(low / step) * step
    ticks = []
    k = 0
    while first + k * step <= high + step * 1e-9:
        ticks.append(round(first + k * step, 12))
        k += 1
    if ticks[-1] < high:
        ticks.append(round(first + k * step, 12))
    return ticks


def _finite(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _label(v: float, step: float) -> str:
    digits = max(0, -int(math.floor(math.log10(step)))) if step > 0 else 0
    return f"{v:.{digits}f}"


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def _dotted(draw, pts, fill, width=1, dash=3, gap=3):
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        length = math.hypot(x1 - x0, y1 - y0)
        if length == 0:
            continue
        t = 0.0
        while t < length:
            t1 = min(length, t + dash)
            draw.line([(x0 + (x1 - x0) * t / length, y0 + (y1 - y0) * t / length),
                       (x0 + (x1 - x0) * t1 / length, y0 + (y1 - y0) * t1 / length)], fill=fill, width=width)
            t = t1 + gap


def plot_fitness_png(path: Path, rows, title: str = "") -> None:
    from PIL import Image, ImageDraw

    gens = [r["gen"] for r in rows]
    # a staged run's best/mean are grid fitness; its best so far is robot fitness (never one axis
    # of one quantity pretending otherwise: the labels say which world each line is)
    staged = bool(rows) and rows[0].get("world") == "staged"
    tag = "grid " if staged else ""
    series = [(f"{tag}best", [r["best"] for r in rows], BLUE, 4, False),
              (f"{tag}mean", [r["mean"] for r in rows], ORANGE, 2, False)]
    if staged:
        series.append(("robot best", [_finite(r.get("robot_best")) for r in rows], GREEN, 2, False))
    # best so far is drawn last, dashed and in its own colour: where it equals the best (with
    # elitism, every generation) it lies on top of the best line instead of hiding under it
    series.append(("robot best so far" if staged else "best so far", [r["best_so_far"] for r in rows],
                   PURPLE, 2, True))
    values = [v for _, vs, _, _, _ in series for v in vs if math.isfinite(v)]
    img = Image.new("RGB", (WIDTH, HEIGHT), (255, 255, 255))
    draw = ImageDraw.Draw(img)
    small, big = _font(11), _font(13)
    x0, x1, y0, y1 = LEFT, WIDTH - RIGHT, HEIGHT - BOTTOM, TOP
    g_low, g_high = min(gens, default=0), max(gens, default=1)
    xt = nice_ticks(g_low, g_high, 8) if g_high > g_low else [g_low - 1, g_low, g_low + 1]
    yt = nice_ticks(min(values, default=0.0), max(values, default=1.0), 7)
    xs, ys = (xt[0], xt[-1] if xt[-1] > xt[0] else xt[0] + 1), (yt[0], yt[-1] if yt[-1] > yt[0] else yt[0] + 1)

    def px(g, v):
        return (x0 + (g - xs[0]) / (xs[1] - xs[0]) * (x1 - x0), y0 - (v - ys[0]) / (ys[1] - ys[0]) * (y0 - y1))

    xstep = xt[1] - xt[0] if len(xt) > 1 else 1
    ystep = yt[1] - yt[0] if len(yt) > 1 else 1
    for t in xt:
        x, _ = px(t, ys[0])
        draw.line([(x, y1), (x, y0)], fill=GRID)
        draw.line([(x, y0), (x, y0 + 4)], fill=AXIS)
        draw.text((x, y0 + 6), _label(t, xstep), fill=TEXT, font=small, anchor="ma")
    for t in yt:
        _, y = px(xs[0], t)
        draw.line([(x0, y), (x1, y)], fill=GRID)
        draw.line([(x0 - 4, y), (x0, y)], fill=AXIS)
        draw.text((x0 - 6, y), _label(t, ystep), fill=TEXT, font=small, anchor="rm")
    draw.rectangle([x0, y1, x1, y0], outline=AXIS)
    for _, vs, colour, width, dotted in series:
        pts = [px(g, v) for g, v in zip(gens, vs) if math.isfinite(v)]
        if len(pts) == 1:
            x, y = pts[0]
            draw.ellipse([x - 2, y - 2, x + 2, y + 2], fill=colour)
        elif dotted:
            _dotted(draw, pts, colour, width)
        elif pts:
            draw.line(pts, fill=colour, width=width, joint="curve")
    draw.text(((x0 + x1) / 2, HEIGHT - 18), "generation", fill=TEXT, font=big, anchor="mm")
    label = Image.new("RGB", (120, 18), (255, 255, 255))
    ImageDraw.Draw(label).text((60, 9), "fitness", fill=TEXT, font=big, anchor="mm")
    img.paste(label.rotate(90, expand=True), (8, int((y0 + y1) / 2 - 60)))
    draw.text(((x0 + x1) / 2, TOP / 2), f"{title + ': ' if title else ''}fitness by generation",
              fill=TEXT, font=big, anchor="mm")
    # legend, lower right
    lx, ly = x1 - 160, y0 - 12 - 18 * len(series)
    draw.rectangle([lx - 6, ly - 6, x1 - 8, y0 - 8], fill=(255, 255, 255), outline=GRID)
    for k, (name, _, colour, width, dotted) in enumerate(series):
        y = ly + 18 * k + 6
        seg = [(lx, y), (lx + 24, y)]
        _dotted(draw, seg, colour, width) if dotted else draw.line(seg, fill=colour, width=width)
        draw.text((lx + 30, y), name, fill=TEXT, font=small, anchor="lm")
    from gpvac.sim.picture import png_text

    legend = [("line", colour, name) for name, _, colour, _, _ in series]
    img.save(str(path), format="PNG",
             pnginfo=png_text(f"{title + ': ' if title else ''}fitness by generation", legend,
                              scale="x: generation; y: fitness", units="fitness (the run's fitness function)"))
