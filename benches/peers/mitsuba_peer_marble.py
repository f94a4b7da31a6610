#!/usr/bin/env python3
"""The peer-comparison scene (examples/peer_marble.{toml,texl}) in Mitsuba 3.

Renders the scene with the `llvm_ad_rgb` variant, so the whole camera
sample -- camera ray, intersection, the marble texture, the shadow ray, the
film splat -- is traced by Dr.Jit into one LLVM kernel (the "megakernel";
a second, small kernel develops the film). It renders once cold (tracing
plus LLVM compilation, or a load from Dr.Jit's kernel cache on disk unless
--fresh-kernel-cache), then N times warm, and prints every wall and CPU
time, the median warm time and the camera samples per second. See
benches/peers/README.md for what is matched to texl and what is not.

The marble is a custom Mitsuba texture written in Python whose `eval` is
Dr.Jit arithmetic, so it is traced into the kernel like Mitsuba's own
textures. It computes what examples/peer_marble.texl computes:

    p = P * 2.5                       (P: object space, sphere centre at 0)
    t = 0.5 + 0.5 * sin(2.5 * (p.x + 1.2 * turbulence(p, 8)))
    colour = mix(rgb(0.95, 0.93, 0.90), rgb(0.15, 0.11, 0.10), t)

and the sphere's albedo is 0.8 x colour, as in texl (the bound output
multiplies the material's default kd).
with texl's definitions (src/noise/fractal.rs, lang/SPEC.md §6):
turbulence(p, n) = sum_{i<n} 0.5^i |noise(2^i p)|, the exact unfiltered sum
(no footprint, no offset), and noise = Perlin's improved noise (Perlin,
"Improving Noise", SIGGRAPH 2002): quintic fade, 12 cube-edge gradients
picked by the low 4 bits of the hash, the published permutation doubled to
512 entries. The permutation is read from texl's own table in
src/noise/lattice.rs so the two cannot drift apart.

Usage (from the repository root):

    python3 benches/peers/mitsuba_peer_marble.py --warm 5 --threads 2 \
        --out /tmp/mitsuba.exr

The last line printed is machine-readable for benches/peers/run.sh:

    RESULT engine=mitsuba cold_s=... median_s=... msps=... renders=... \
        cold_cpu_s=... times=T1,T2,... cpu_times=C1,C2,...
"""

import argparse
import math
import os
import re
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
LATTICE_RS = REPO / "src" / "noise" / "lattice.rs"

# Where Debian's libllvm19 puts the shared library (Dr.Jit's LLVM backend
# loads it at run time; it is not linked).
LLVM_CANDIDATES = [
    "/usr/lib/x86_64-linux-gnu/libLLVM-19.so.1",
    "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1",
    "/usr/lib/x86_64-linux-gnu/libLLVM-19.so",
    "/usr/lib/llvm-19/lib/libLLVM.so.1",
    "/usr/lib/llvm-19/lib/libLLVM-19.so",
]

# The scene, as examples/peer_marble.toml states it.
WIDTH = HEIGHT = 512
SPP = 16
LOOK_FROM = [0.0, 2.0, 5.2]
LOOK_AT = [0.0, 0.9, 0.0]
UP = [0.0, 1.0, 0.0]
FOV_DEGREES = 39.6  # texl's `fov` spans the image height (fov_axis 'y')
LIGHT_DIRECTION = [0.55, -0.75, -0.65]  # the way the light travels
# texl's directional `radiance` is the irradiance E on a surface facing the
# light, and its Lambert term is kd * E * cos (src/render/reflection.rs,
# no 1/pi); Mitsuba's diffuse BSDF is kd / pi * E * cos, so E is scaled
# by pi to give the same picture.
TEXL_LIGHT_RADIANCE = 2.0
GROUND_ALBEDO = 0.45
SPHERE_CENTRE = [0.0, 1.0, 0.0]
SPHERE_RADIUS = 1.0
# texl's plane is infinite. Mitsuba's ground is a square; this one ends
# 0.15 pixel below the horizon (atan(2 / 1e4) = 0.011 deg, a pixel is
# 39.6 / 512 = 0.077 deg), where the sensor's default far clip (1e4) also
# cuts it, so the horizon row is darker than texl trace's by about 20
# levels. A 1e5 square loses precision on the near ground (41 dB against
# texl instead of 47), so the square stays this size.
GROUND_HALF_SIZE = 1.0e4

# examples/peer_marble.texl's parameters and colours.
MARBLE_SCALE = 2.5
MARBLE_STRIPES = 2.5
MARBLE_VEINS = 1.2
MARBLE_OCTAVES = 8
MARBLE_LIGHT = (0.95, 0.93, 0.90)
MARBLE_DARK = (0.15, 0.11, 0.10)
# A texl texture output bound to an input *multiplies* the material's own
# value (src/render/scene/material.rs), and the example's marble material
# gives no `diffuse`, so it keeps the loader's default kd = 0.8: the sphere's
# albedo is 0.8 x the marble.
MARBLE_MATERIAL_DIFFUSE = 0.8


def parse_args(argv):
    parser = argparse.ArgumentParser(
        description="Render examples/peer_marble in Mitsuba 3 (llvm_ad_rgb): "
        "one cold render, then N warm ones, with wall times."
    )
    parser.add_argument("--warm", type=int, default=5, metavar="N",
                        help="warm renders after the cold one (default 5)")
    parser.add_argument("--threads", type=int, default=2,
                        help="Dr.Jit worker threads (dr.set_thread_count; default 2)")
    parser.add_argument("--out", type=Path, default=None,
                        help="write the last render: .exr (linear float) or .png (8-bit sRGB)")
    parser.add_argument("--size", type=int, default=WIDTH, metavar="N",
                        help=f"image side in pixels (default {WIDTH})")
    parser.add_argument("--spp", type=int, default=SPP,
                        help=f"samples per pixel (default {SPP}; a square for 'stratified')")
    parser.add_argument("--filter", choices=["tent", "box"], default="tent",
                        help="pixel filter (default tent, radius 1 pixel: texl's default)")
    parser.add_argument("--sampler", choices=["stratified", "independent"],
                        default="stratified",
                        help="sampler (default stratified: texl's jittered n x n grid)")
    parser.add_argument("--albedo", choices=["marble", "constant"], default="marble",
                        help="sphere albedo: the marble, or a constant grey 0.8 x 0.5 "
                        "(subtract the two timings for the marble's cost)")
    parser.add_argument("--same-seed", action="store_true",
                        help="warm renders reuse seed 0 (default: seed = render index)")
    parser.add_argument("--fresh-kernel-cache", action="store_true",
                        help="compile the cold render for real: point Dr.Jit's on-disk "
                        "kernel cache ($HOME/.drjit) at an empty temporary directory")
    parser.add_argument("--check-texture", action="store_true",
                        help="instead of rendering: evaluate the marble at points on the "
                        "sphere here and with `texl eval --precision f32`, print the "
                        "largest difference, exit 1 if it exceeds 1e-4")
    parser.add_argument("--texl", type=Path, default=REPO / "target" / "ci" / "texl",
                        help="the texl binary for --check-texture (default target/ci/texl)")
    args = parser.parse_args(argv)
    if args.warm < 1:
        parser.error("--warm must be at least 1")
    if args.threads < 1:
        parser.error("--threads must be at least 1")
    if args.size < 1:
        parser.error("--size must be at least 1")
    if args.spp < 1:
        parser.error("--spp must be at least 1")
    if args.sampler == "stratified" and math.isqrt(args.spp) ** 2 != args.spp:
        parser.error(f"--spp {args.spp}: the stratified sampler needs a square count")
    if args.out is not None and args.out.suffix.lower() not in (".exr", ".png"):
        parser.error(f"--out {args.out}: use .exr or .png")
    return args


def find_libllvm():
    """Points Dr.Jit at an LLVM shared library unless the caller already has."""
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        return os.environ["DRJIT_LIBLLVM_PATH"]
    for candidate in LLVM_CANDIDATES:
        if os.path.exists(candidate):
            os.environ["DRJIT_LIBLLVM_PATH"] = candidate
            return candidate
    return None


def read_permutation(path=LATTICE_RS):
    """texl's PERLIN_PERMUTATION from its Rust source, checked to be 0..255."""
    try:
        source = path.read_text()
    except OSError as error:
        sys.exit(f"error: cannot read the permutation from {path}: {error}")
    match = re.search(r"PERLIN_PERMUTATION:\s*\[u8;\s*256\]\s*=\s*\[([^\]]*)\]", source)
    if match is None:
        sys.exit(f"error: {path}: no `PERLIN_PERMUTATION: [u8; 256] = [...]` table")
    table = [int(entry) for entry in match.group(1).replace("\n", " ").split(",")
             if entry.strip()]
    if sorted(table) != list(range(256)):
        sys.exit(f"error: {path}: PERLIN_PERMUTATION is not a permutation of 0..255")
    return table


def marble_functions(mi, dr, permutation):
    """`marble(x, y, z) -> (r, g, b)` of object-space P, as Dr.Jit arithmetic."""
    Float, UInt32, Int32 = mi.Float, mi.UInt32, mi.Int32
    # Doubled so P[P[x] + y] needs no second wrap. An evaluated array: the
    # kernel gathers from it instead of baking 512 constants in.
    table = UInt32(permutation + permutation)
    dr.make_opaque(table)

    def fade(t):
        # 6t^5 - 15t^4 + 10t^3 in the reference's operation order.
        return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)

    def lerp(t, a, b):
        return a + t * (b - a)

    def grad(hash_index, x, y, z):
        # One of the 12 cube-edge gradients (16 entries, 4 repeated) dotted
        # with the offset, chosen by the low 4 bits of the permuted hash.
        h = dr.gather(UInt32, table, hash_index) & 15
        u = dr.select(h < 8, x, y)
        v = dr.select(h < 4, y, dr.select((h == 12) | (h == 14), x, z))
        return (dr.select((h & 1) == 0, u, -u)
                + dr.select((h & 2) == 0, v, -v))

    def noise(x, y, z):
        fx, fy, fz = dr.floor(x), dr.floor(y), dr.floor(z)
        # floor(x) mod 256 (two's complement & 255 is the floor modulo).
        cx = UInt32(Int32(fx)) & 255
        cy = UInt32(Int32(fy)) & 255
        cz = UInt32(Int32(fz)) & 255
        x, y, z = x - fx, y - fy, z - fz
        u, v, w = fade(x), fade(y), fade(z)
        a = dr.gather(UInt32, table, cx) + cy
        aa = dr.gather(UInt32, table, a) + cz
        ab = dr.gather(UInt32, table, a + 1) + cz
        b = dr.gather(UInt32, table, cx + 1) + cy
        ba = dr.gather(UInt32, table, b) + cz
        bb = dr.gather(UInt32, table, b + 1) + cz
        x1, y1, z1 = x - 1.0, y - 1.0, z - 1.0
        return lerp(
            w,
            lerp(v,
                 lerp(u, grad(aa, x, y, z), grad(ba, x1, y, z)),
                 lerp(u, grad(ab, x, y1, z), grad(bb, x1, y1, z))),
            lerp(v,
                 lerp(u, grad(aa + 1, x, y, z1), grad(ba + 1, x1, y, z1)),
                 lerp(u, grad(ab + 1, x, y1, z1), grad(bb + 1, x1, y1, z1))),
        )

    def turbulence(x, y, z, octaves):
        # texl's exact-octave turbulence: freq *= 2, amp *= 0.5, sum amp |n|.
        total = Float(0.0)
        freq, amp = 1.0, 1.0
        for _ in range(octaves):
            total += amp * dr.abs(noise(x * freq, y * freq, z * freq))
            freq *= 2.0
            amp *= 0.5
        return total

    def marble(x, y, z):
        px, py, pz = x * MARBLE_SCALE, y * MARBLE_SCALE, z * MARBLE_SCALE
        turb = turbulence(px, py, pz, MARBLE_OCTAVES)
        t = 0.5 + 0.5 * dr.sin(MARBLE_STRIPES * (px + MARBLE_VEINS * turb))
        # mix(a, b, t) = a (1 - t) + b t, texl's definition.
        return tuple(a * (1.0 - t) + b * t for a, b in zip(MARBLE_LIGHT, MARBLE_DARK))

    return noise, marble


def define_texture(mi, dr, permutation):
    """Registers the marble as the Mitsuba texture plugin `peer_marble`."""
    _, marble = marble_functions(mi, dr, permutation)

    class PeerMarble(mi.Texture):
        """examples/peer_marble.texl on a sphere centred at `centre`; P is
        the object-space point, as texl's default texture space gives it."""

        def __init__(self, props):
            mi.Texture.__init__(self, props)
            self.centre = [props.get("centre_x", 0.0), props.get("centre_y", 0.0),
                           props.get("centre_z", 0.0)]

        def eval(self, si, active=True):
            colour = marble(si.p.x - self.centre[0], si.p.y - self.centre[1],
                            si.p.z - self.centre[2])
            return mi.Color3f(*[MARBLE_MATERIAL_DIFFUSE * c for c in colour])

        def eval_1(self, si, active=True):
            return mi.luminance(self.eval(si, active))

        def mean(self):
            return 0.5

        def is_spatially_varying(self):
            return True

        def traverse(self, callback):
            pass

        def to_string(self):
            return "PeerMarble[examples/peer_marble.texl]"

    mi.register_texture("peer_marble", lambda props: PeerMarble(props))


def scene_dict(mi, args):
    T = mi.ScalarTransform4f
    if args.albedo == "marble":
        sphere_albedo = {"type": "peer_marble", "centre_x": SPHERE_CENTRE[0],
                         "centre_y": SPHERE_CENTRE[1], "centre_z": SPHERE_CENTRE[2]}
    else:
        sphere_albedo = {"type": "rgb", "value": [MARBLE_MATERIAL_DIFFUSE * 0.5] * 3}
    return {
        "type": "scene",
        # Direct light only; one emitter sample (one shadow ray, the light
        # is the only emitter) per hit and no BSDF sample: a BSDF-sampled
        # ray can never hit a delta light, so it would be wasted work that
        # texl does not do.
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {
            "type": "perspective",
            "fov": FOV_DEGREES,
            "fov_axis": "y",
            "to_world": T.look_at(origin=LOOK_FROM, target=LOOK_AT, up=UP),
            "film": {
                "type": "hdrfilm",
                "width": args.size,
                "height": args.size,
                "pixel_format": "rgb",
                "component_format": "float32",
                "rfilter": {"type": args.filter},
            },
            "sampler": {"type": args.sampler, "sample_count": args.spp},
        },
        "light": {
            "type": "directional",
            "direction": LIGHT_DIRECTION,
            "irradiance": {"type": "rgb", "value": [math.pi * TEXL_LIGHT_RADIANCE] * 3},
        },
        # A rectangle spans [-1, 1]^2 in z = 0 facing +z; turned to face +y.
        "ground": {
            "type": "rectangle",
            "to_world": T().rotate(axis=[1, 0, 0], angle=-90).scale(GROUND_HALF_SIZE),
            "bsdf": {"type": "diffuse",
                     "reflectance": {"type": "rgb", "value": [GROUND_ALBEDO] * 3}},
        },
        "sphere": {
            "type": "sphere",
            "center": SPHERE_CENTRE,
            "radius": SPHERE_RADIUS,
            "bsdf": {"type": "diffuse", "reflectance": sphere_albedo},
        },
    }


# Perlin's improved noise at this point (lang/SPEC.md, noise::gradient docs).
NOISE_REFERENCE_POINT = (3.14, 42.0, 7.0)
NOISE_REFERENCE_VALUE = 0.13691995878400012
CHECK_POINTS = 4096
CHECK_TOLERANCE = 1e-4


def sphere_points(count):
    """`count` points spread over the unit sphere (a Fibonacci spiral)."""
    golden_angle = math.pi * (3.0 - math.sqrt(5.0))
    points = []
    for i in range(count):
        y = 1.0 - 2.0 * (i + 0.5) / count
        r = math.sqrt(max(0.0, 1.0 - y * y))
        points.append((r * math.cos(golden_angle * i), y, r * math.sin(golden_angle * i)))
    return points


def check_texture(mi, dr, args):
    """The Dr.Jit marble against texl's own evaluation of peer_marble.texl."""
    import subprocess
    import tempfile

    noise, marble = marble_functions(mi, dr, read_permutation())
    value = noise(*[mi.Float(c) for c in NOISE_REFERENCE_POINT])[0]
    print(f"noise{NOISE_REFERENCE_POINT} = {value:.9f} (f64 reference "
          f"{NOISE_REFERENCE_VALUE:.9f}, difference {abs(value - NOISE_REFERENCE_VALUE):.2e})")
    points = sphere_points(CHECK_POINTS)
    ours = marble(*[mi.Float([p[axis] for p in points]) for axis in range(3)])
    if not args.texl.exists():
        sys.exit(f"error: {args.texl} is not built: cargo build --profile ci (or --texl PATH)")
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as csv:
        csv.write("x,y,z\n")
        csv.writelines(f"{x!r},{y!r},{z!r}\n" for x, y, z in points)
    try:
        run = subprocess.run([str(args.texl), "eval", str(REPO / "examples" / "peer_marble.texl"),
                              "--points", csv.name, "--precision", "f32"],
                             capture_output=True, text=True, check=False)
    finally:
        os.unlink(csv.name)
    if run.returncode != 0:
        sys.exit(f"error: texl eval failed:\n{run.stderr}")
    rows = [line.split(",") for line in run.stdout.strip().splitlines()[1:]]
    if len(rows) != len(points):
        sys.exit(f"error: texl eval gave {len(rows)} rows for {len(points)} points")
    worst = 0.0
    for i, row in enumerate(rows):
        for channel in range(3):
            worst = max(worst, abs(float(row[-3 + channel]) - ours[channel][i]))
    print(f"marble at {len(points)} points on the sphere: largest |Mitsuba - texl| = {worst:.2e}")
    failures = []
    if not abs(value - NOISE_REFERENCE_VALUE) < 1e-5:
        failures.append("noise off the reference by 1e-5 or more")
    if not worst <= CHECK_TOLERANCE:
        failures.append(f"marble off texl's by more than {CHECK_TOLERANCE}")
    if failures:
        print("FAIL: " + "; ".join(failures))
        sys.exit(1)
    print("ok")


def render_once(mi, dr, scene, spp, seed):
    """(image, wall seconds, CPU seconds of the whole process, all threads)."""
    start, start_cpu = time.perf_counter(), time.process_time()
    image = mi.render(scene, spp=spp, seed=seed)
    dr.eval(image)
    dr.sync_thread()  # wait for the kernel, not just its launch
    return image, time.perf_counter() - start, time.process_time() - start_cpu


def main(argv):
    args = parse_args(argv)
    llvm = find_libllvm()
    if args.fresh_kernel_cache:
        # Dr.Jit keeps compiled kernels in $HOME/.drjit and reads it at
        # import; an empty HOME makes the cold render compile.
        import atexit
        import shutil
        import tempfile
        fresh_home = tempfile.mkdtemp(prefix="mitsuba-peer-home-")
        atexit.register(shutil.rmtree, fresh_home, ignore_errors=True)
        os.environ["HOME"] = fresh_home
    import drjit as dr
    import mitsuba as mi

    try:
        mi.set_variant("llvm_ad_rgb")
    except Exception as error:  # noqa: BLE001 - Dr.Jit reports a missing LLVM here
        sys.exit(f"error: variant llvm_ad_rgb unavailable ({error}); "
                 f"DRJIT_LIBLLVM_PATH={llvm or 'unset'}: install Debian's libllvm19")
    dr.set_thread_count(args.threads)
    if args.check_texture:
        check_texture(mi, dr, args)
        return
    define_texture(mi, dr, read_permutation())
    scene = mi.load_dict(scene_dict(mi, args))

    samples = args.size * args.size * args.spp
    print(f"Mitsuba {mi.__version__}, Dr.Jit {dr.__version__}, variant {mi.variant()}, "
          f"LLVM {llvm or 'default'}, {dr.thread_count()} threads")
    print(f"{args.size}x{args.size}, {args.spp} spp, {args.sampler} sampler, "
          f"{args.filter} filter, {args.albedo} albedo")
    image, cold, cold_cpu = render_once(mi, dr, scene, args.spp, 0)
    how = "tracing + LLVM compile" if args.fresh_kernel_cache else \
        "tracing + LLVM compile, or a load from the kernel cache"
    print(f"cold render: {cold:.3f} s, {cold_cpu:.3f} s CPU ({how})")
    warm, warm_cpu = [], []
    for index in range(args.warm):
        seed = 0 if args.same_seed else index + 1
        image, seconds, cpu = render_once(mi, dr, scene, args.spp, seed)
        warm.append(seconds)
        warm_cpu.append(cpu)
        print(f"warm render {index + 1}: {seconds:.3f} s, {cpu:.3f} s CPU, "
              f"{samples / seconds / 1e6:.2f} M samples/s")
    median = statistics.median(warm)
    print(f"median warm: {median:.3f} s, {samples / median / 1e6:.2f} M camera samples/s "
          f"({samples} camera samples)")
    if args.out is not None:
        bitmap = mi.Bitmap(image)
        if args.out.suffix.lower() == ".png":
            bitmap = bitmap.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=True)
        bitmap.write(str(args.out))
        print(f"wrote {args.out}")
    print(f"RESULT engine=mitsuba cold_s={cold:.4f} median_s={median:.4f} "
          f"msps={samples / median / 1e6:.3f} renders={len(warm)} "
          f"cold_cpu_s={cold_cpu:.4f} "
          f"times={','.join(f'{s:.4f}' for s in warm)} "
          f"cpu_times={','.join(f'{s:.4f}' for s in warm_cpu)}")


if __name__ == "__main__":
    main(sys.argv[1:])
