#!/usr/bin/env python3
"""PSNR of two renders in 8-bit sRGB, the way a person sees them.

    python3 benches/peers/compare.py REFERENCE TEST [--diff DIFF.png]

Each image is a .png (taken as 8-bit sRGB, used as is) or a linear float
.exr / .hdr, encoded exactly as texl's film encodes a PNG
(src/render/film.rs `to_srgb8`: clamp to [0, 1], the IEC 61966-2-1 curve,
`floor(255 v + 0.5)`), so a texl EXR and a texl PNG of one render compare
equal. PSNR = 10 log10(255^2 / MSE) over the R, G and B of every pixel.
Also printed: each image's mean, the mean signed difference (a brightness
bias shows up here, noise does not), the share of pixels off by more than
8 levels, and PSNR per horizontal third of the frame (on the peer scene:
the top holds the horizon and the sky, the middle the sphere, the bottom
the ground in front of it). `--diff` writes |TEST - REFERENCE| x 8 as a PNG.

Image I/O goes through Mitsuba's Bitmap (scalar variant), so this needs
only the Mitsuba wheel the harness already uses, no numpy.
"""

import argparse
import math
import sys
from pathlib import Path


def linear_to_srgb8(value):
    value = min(max(value, 0.0), 1.0)  # NaN -> 0 like the film's clamp
    if value != value:
        value = 0.0
    if value <= 0.0031308:
        encoded = 12.92 * value
    else:
        encoded = 1.055 * value ** (1.0 / 2.4) - 0.055
    return min(max(int(encoded * 255.0 + 0.5), 0), 255)


def load_srgb8(mi, path):
    """(width, height, bytes RGB interleaved) of `path`."""
    suffix = path.suffix.lower()
    if suffix not in (".png", ".exr", ".hdr"):
        sys.exit(f"error: {path}: unknown extension (use .png, .exr or .hdr)")
    try:
        bitmap = mi.Bitmap(str(path))
    except Exception as error:  # noqa: BLE001 - Mitsuba raises RuntimeError
        sys.exit(f"error: {path}: cannot read: {error}")
    width, height = bitmap.size()
    if suffix == ".png":
        # As floats but still encoded (srgb_gamma=True keeps the curve):
        # byte / 255, so rounding recovers the byte exactly.
        encoded = bitmap.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32,
                                 srgb_gamma=True)
        values = mi.TensorXf(encoded).array
        return width, height, bytes(min(max(int(v * 255.0 + 0.5), 0), 255) for v in values)
    linear = bitmap.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=False)
    values = mi.TensorXf(linear).array
    return width, height, bytes(linear_to_srgb8(v) for v in values)


def write_levels(mi, path, width, height, levels):
    """Writes 8-bit levels (RGB interleaved) as a PNG, byte for byte."""
    tensor = mi.TensorXf([v / 255.0 for v in levels], shape=(height, width, 3))
    bitmap = mi.Bitmap(tensor)
    bitmap.set_srgb_gamma(True)  # the levels are already display values
    bitmap.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=True).write(str(path))


def psnr(squared_error_sum, count):
    if count == 0:
        return float("nan")
    mse = squared_error_sum / count
    return math.inf if mse == 0 else 10.0 * math.log10(255.0 * 255.0 / mse)


def compare(width, height, reference, test):
    """The figures the module docstring lists, as a dict."""
    total = 0
    signed = 0
    far_pixels = 0
    thirds = [0, 0, 0]
    row_bytes = 3 * width
    for y in range(height):
        third = min(3 * y // height, 2)
        base = y * row_bytes
        for x in range(width):
            worst = 0
            for c in range(3):
                d = test[base + 3 * x + c] - reference[base + 3 * x + c]
                total += d * d
                thirds[third] += d * d
                signed += d
                worst = max(worst, abs(d))
            if worst > 8:
                far_pixels += 1
    count = 3 * width * height
    rows_per_third = [sum(1 for y in range(height) if min(3 * y // height, 2) == t)
                      for t in range(3)]
    return {
        "psnr": psnr(total, count),
        "thirds": [psnr(thirds[t], 3 * width * rows_per_third[t]) for t in range(3)],
        "mean_reference": sum(reference) / count,
        "mean_test": sum(test) / count,
        "mean_signed": signed / count,
        "far_share": far_pixels / (width * height),
    }


def main(argv):
    parser = argparse.ArgumentParser(
        description="PSNR in 8-bit sRGB between two renders (.png sRGB or linear .exr/.hdr)."
    )
    parser.add_argument("reference", type=Path)
    parser.add_argument("test", type=Path)
    parser.add_argument("--diff", type=Path, default=None,
                        help="write |test - reference| x 8 as an 8-bit PNG")
    args = parser.parse_args(argv)
    if args.diff is not None and args.diff.suffix.lower() != ".png":
        parser.error(f"--diff {args.diff}: use .png")

    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    w0, h0, reference = load_srgb8(mi, args.reference)
    w1, h1, test = load_srgb8(mi, args.test)
    if (w0, h0) != (w1, h1):
        sys.exit(f"error: {args.test} is {w1}x{h1}, {args.reference} is {w0}x{h0}")
    result = compare(w0, h0, reference, test)
    print(f"{args.test} against {args.reference}, {w0}x{h0}, 8-bit sRGB")
    print(f"PSNR {result['psnr']:.2f} dB "
          f"(top third {result['thirds'][0]:.2f}, middle {result['thirds'][1]:.2f}, "
          f"bottom {result['thirds'][2]:.2f})")
    print(f"mean level: reference {result['mean_reference']:.2f}, test {result['mean_test']:.2f}, "
          f"test - reference {result['mean_signed']:+.3f}")
    print(f"pixels off by more than 8 levels: {100.0 * result['far_share']:.2f} %")
    if args.diff is not None:
        diff = bytes(min(255, 8 * abs(a - b)) for a, b in zip(test, reference))
        write_levels(mi, args.diff, w0, h0, diff)
        print(f"wrote {args.diff}")


if __name__ == "__main__":
    main(sys.argv[1:])
