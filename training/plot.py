"""Loss curves as a PNG, drawn with PIL (no plotting library is needed)."""
from PIL import Image, ImageDraw

COLOURS = {"train": (40, 90, 200), "validation": (220, 80, 30)}


def plot_curves(curves, best_epoch, path, size=(480, 300)):
    width, height = size
    margin = 40
    image = Image.new("RGB", size, "white")
    draw = ImageDraw.Draw(image)
    values = [v for c in curves.values() for v in c]
    top, epochs = max(values) * 1.05, max(len(c) for c in curves.values())
    x = lambda i: margin + (width - 2 * margin) * i / max(epochs - 1, 1)
    y = lambda v: height - margin - (height - 2 * margin) * v / top
    draw.rectangle([margin, margin, width - margin, height - margin], outline=(160, 160, 160))
    draw.text((margin, height - margin + 8), f"epochs 1-{epochs}; loss 0-{top:.3f}", fill="black")
    for n, (name, curve) in enumerate(curves.items()):
        draw.line([(x(i), y(v)) for i, v in enumerate(curve)], fill=COLOURS[name], width=2)
        draw.text((margin + 8, margin + 6 + 14 * n), name, fill=COLOURS[name])
    draw.line([(x(best_epoch), margin), (x(best_epoch), height - margin)], fill=(120, 120, 120))
    image.save(path)
