#!/usr/bin/env python3
"""Golden values for texl's cellular noise, cellnoise and hash.

An independent implementation of the definition in src/noise/cellular.rs
(and lang/SPEC.md), in plain Python (IEEE double arithmetic, the same
operations in the same order, so the f64 results must match bit for bit):

- a cell's hash folds its integer coordinates floor(x) (wrapping 32-bit,
  saturating past +-2^31) through Wellons' lowbias32 mixer, from the seed
  0x9e3779b9: h = mix(h ^ c) per coordinate;
- the feature point of cell c is c + (0.5 + jitter * (r - 0.5)) per axis,
  r = (mix(h ^ salt[axis]) >> 8) / 2^24, jitter clamped to [0, 1];
- F1 and F2 are the two smallest distances to the feature points of the
  3^n cells around floor(p), visited x fastest, first strict minimum kept;
  Euclidean distances are compared squared and rooted at the end;
- the id is (mix(h ^ salt[4]) >> 8) / 2^24 of the nearest point's cell;
- cellnoise(p) is that id of floor(p); hash(p) the same fold over the f32
  bits of each coordinate (-0 as +0) with salt[3].

Writes tests/golden/cellular.csv (run from anywhere; deterministic):
    python3 tests/golden/cellular.py
Columns: kind, dims, metric, jitter, x, y, z, w (unused coordinates 0),
f1, f2, id, px, py, pz, pw (cellular rows), or value (cellnoise, hash rows,
in the f1 column). Floats are printed with repr (round-trip exact).
"""

import math
import os
import random
import struct

MASK = 0xFFFFFFFF
SEED = 0x9E3779B9
SALT = [0x68E31DA4, 0xB5297A4D, 0x1B56C4E9, 0x7F4A7C15, 0x2C1B3C6D]


def mix(x):
    x &= MASK
    x ^= x >> 16
    x = (x * 0x7FEB352D) & MASK
    x ^= x >> 15
    x = (x * 0x846CA68B) & MASK
    x ^= x >> 16
    return x


def hash_cell(coords):
    h = SEED
    for c in coords:
        h = mix(h ^ (c & MASK))
    return h


def unit(h, salt):
    return float(mix(h ^ salt) >> 8) * (1.0 / 16777216.0)


def cell_index(x):
    f = math.floor(x)
    return max(-(2**31), min(2**31 - 1, int(f))), float(f)


def feature(cell, offset, jitter):
    h = hash_cell([c + o for c, o in zip(cell, offset)])
    q = [0.5 + jitter * (unit(h, SALT[a]) - 0.5) for a in range(len(offset))]
    return q, h


def key(metric, d):
    if metric == 0:
        k = d[0] * d[0]
        for x in d[1:]:
            k = k + x * x
        return k
    if metric == 1:
        k = abs(d[0])
        for x in d[1:]:
            k = k + abs(x)
        return k
    k = abs(d[0])
    for x in d[1:]:
        if abs(x) > k:
            k = abs(x)
    return k


def offsets(n):
    for i in range(3**n):
        o, rest = [], i
        for _ in range(n):
            o.append(rest % 3 - 1)
            rest //= 3
        yield o


def cellular(p, jitter, metric):
    jitter = 1.0 if jitter >= 1.0 else (jitter if jitter >= 0.0 else 0.0)
    cells = [cell_index(x) for x in p]
    cell = [c for c, _ in cells]
    frac = [x - f for x, (_, f) in zip(p, cells)]
    k1 = k2 = math.inf
    best = second = None
    for o in offsets(len(p)):
        q, _ = feature(cell, o, jitter)
        k = key(metric, [f - (float(oa) + qa) for f, oa, qa in zip(frac, o, q)])
        if k < k1:
            k2, second = k1, best
            k1, best = k, o
        elif k < k2:
            k2, second = k, o
    dist = math.sqrt if metric == 0 else (lambda k: k)
    q1, h1 = feature(cell, best, jitter)
    point = [((x - f) + float(oa)) + qa for x, f, oa, qa in zip(p, frac, best, q1)]
    return dist(k1), dist(k2), unit(h1, SALT[4]), point


def cell_noise(p):
    return unit(hash_cell([cell_index(x)[0] for x in p]), SALT[4])


def f32_bits(x):
    b = struct.unpack("<I", struct.pack("<f", x))[0]
    return 0 if x == 0.0 else b


def point_hash(p):
    return unit(hash_cell([f32_bits(x) for x in p]), SALT[3])


def main():
    rng = random.Random(1996)
    points = []
    for dims in (2, 3, 4):
        for _ in range(60):
            points.append([rng.uniform(-8.0, 8.0) for _ in range(dims)])
        for _ in range(10):
            points.append([rng.uniform(-1e5, 1e5) for _ in range(dims)])
        points.append([0.5] * dims)
        points.append([-0.25] * dims)
        points.append([float(i) for i in range(dims)])
    rows = []
    for p in points:
        for metric in (0, 1, 2):
            for jitter in (0.0, 0.5, 1.0):
                f1, f2, cid, point = cellular(p, jitter, metric)
                coords = p + [0.0] * (4 - len(p))
                pt = point + [0.0] * (4 - len(point))
                rows.append(["cellular", len(p), metric, jitter] + coords + [f1, f2, cid] + pt)
    for p in points:
        for dims in range(1, len(p) + 1):
            q = p[:dims]
            coords = q + [0.0] * (4 - dims)
            rows.append(["cellnoise", dims, 0, 0.0] + coords + [cell_noise(q), 0.0, 0.0] + [0.0] * 4)
            rows.append(["hash", dims, 0, 0.0] + coords + [point_hash(q), 0.0, 0.0] + [0.0] * 4)
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "cellular.csv")
    with open(out, "w") as f:
        f.write("kind,dims,metric,jitter,x,y,z,w,f1,f2,id,px,py,pz,pw\n")
        for r in rows:
            f.write(",".join(repr(v) if isinstance(v, float) else str(v) for v in r) + "\n")


if __name__ == "__main__":
    main()
