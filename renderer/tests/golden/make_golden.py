#!/usr/bin/env python3
"""Independent oracle for the renderer's golden-image test (pure Python 3, no numpy).

Writes, next to this script:
  small_scene.json        the scene (vertices, per-vertex colours, triangles, per-triangle ids,
                          camera) that the Rust test uploads and renders;
  small_scene.rgb.png     8-bit RGB: vertex colours interpolated with the ray's barycentrics;
  small_scene.depth.f32   little-endian f32 z-depth in metres, row-major, 0 = nothing hit;
  small_scene.instance.png 16-bit grey instance ids;
  small_scene.ambiguous.png 8-bit mask (255) of pixels within 0.01 px of a silhouette.
Each pixel is a ray through its centre (i + 0.5, j + 0.5) of a pinhole camera (OpenCV axes,
continuous pixel coordinates), intersected with every triangle in double precision
(Moller-Trumbore); the nearest hit with near <= z <= far wins. Nothing here runs the renderer.
Run: python3 renderer/tests/golden/make_golden.py
"""
import json
import math
import os
import struct
import zlib

W, H = 128, 96
FX, FY, CX, CY = 100.0, 100.0, 64.0, 48.0
NEAR, FAR = 0.1, 20.0

positions, colors, triangles, ids = [], [], [], []


def add_quad(corners, cols, instance):
    base = len(positions)
    positions.extend(corners)
    colors.extend(cols)
    triangles.append([base, base + 1, base + 2])
    triangles.append([base, base + 2, base + 3])
    ids.extend([instance, instance])


def add_box(lo, hi, instance, tint):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    # Corner colours vary with position so interpolation is visible.
    def col(p):
        return [
            min(255, int(tint[0] + 60 * (p[0] - x0) / (x1 - x0))),
            min(255, int(tint[1] + 60 * (p[1] - y0) / (y1 - y0))),
            min(255, int(tint[2] + 60 * (p[2] - z0) / (z1 - z0))),
        ]
    faces = [
        [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)],
        [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],
        [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)],
        [(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)],
        [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)],
        [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],
    ]
    for f in faces:
        add_quad([list(p) for p in f], [col(p) for p in f], instance)


# Replica-like world, z up: a floor, three boxes, a wall.
add_quad([[-3.1, -1.3, 0.0], [3.3, -1.3, 0.0], [3.3, 5.7, 0.0], [-3.1, 5.7, 0.0]],
         [[200, 180, 150], [90, 170, 200], [60, 60, 90], [220, 90, 40]], 1)
add_box((-1.13, 1.07, 0.0), (-0.21, 1.93, 0.71), 5, (180, 40, 30))
add_box((0.37, 2.11, 0.0), (1.29, 2.87, 1.23), 9, (30, 150, 60))
add_box((-0.47, 3.01, 0.43), (0.61, 3.53, 0.97), 12, (40, 60, 170))
add_quad([[-3.1, 5.1, 0.0], [3.3, 5.1, 0.0], [3.3, 5.1, 2.6], [-3.1, 5.1, 2.6]],
         [[120, 120, 120], [140, 100, 100], [250, 250, 250], [100, 140, 100]], 3)

# Camera: at (0.17, -1.9, 1.6), looking along world +Y pitched down by 25 degrees.
pitch = math.radians(25.0)
# OpenCV camera axes in world coordinates (columns of world_from_camera).
x_axis = [1.0, 0.0, 0.0]
z_axis = [0.0, math.cos(pitch), -math.sin(pitch)]          # forward
y_axis = [0.0, -math.sin(pitch), -math.cos(pitch)]         # down in the image
rotation = [[x_axis[r], y_axis[r], z_axis[r]] for r in range(3)]  # row-major
translation = [0.17, -1.9, 1.6]


def to_camera(p):
    d = [p[k] - translation[k] for k in range(3)]
    # camera_from_world rotation = transpose(rotation)
    return [sum(rotation[r][c] * d[r] for r in range(3)) for c in range(3)]


cam = [to_camera(p) for p in positions]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cast(px, py):
    """Nearest hit (z, triangle, u, v) of the ray through continuous pixel point (px, py)."""
    d = [(px - CX) / FX, (py - CY) / FY, 1.0]
    best = None
    for t_index, (a, b, c) in enumerate(triangles):
        p0, p1, p2 = cam[a], cam[b], cam[c]
        e1, e2 = sub(p1, p0), sub(p2, p0)
        pv = cross(d, e2)
        det = dot(e1, pv)
        if abs(det) < 1e-15:
            continue
        s = [-p0[0], -p0[1], -p0[2]]
        u = dot(s, pv) / det
        qv = cross(s, e1)
        v = dot(d, qv) / det
        t = dot(e2, qv) / det  # ray origin 0, direction with z = 1: t is the z-depth
        if u < 0 or v < 0 or u + v > 1 or t < NEAR or t > FAR:
            continue
        if best is None or t < best[0]:
            best = (t, t_index, u, v)
    return best


# Rasterisers snap vertices to a sub-pixel grid (1/256 px or coarser), so a pixel whose centre
# lies within a few hundredths of a pixel of a silhouette can go either way. Such pixels are
# marked ambiguous (instance id differs when the ray moves by 0.01 px) and not compared.
JITTER = 0.01
rgb = bytearray(3 * W * H)
depth = [0.0] * (W * H)
inst = [0] * (W * H)
ambiguous = bytearray(W * H)
for j in range(H):
    for i in range(W):
        k = j * W + i
        best = cast(i + 0.5, j + 0.5)
        centre_id = ids[best[1]] if best else 0
        for dx, dy in ((JITTER, 0), (-JITTER, 0), (0, JITTER), (0, -JITTER)):
            other = cast(i + 0.5 + dx, j + 0.5 + dy)
            if (ids[other[1]] if other else 0) != centre_id:
                ambiguous[k] = 255
        if best is None:
            continue
        t, t_index, u, v = best
        a, b, c = triangles[t_index]
        depth[k] = t
        inst[k] = ids[t_index]
        for ch in range(3):
            val = (1 - u - v) * colors[a][ch] + u * colors[b][ch] + v * colors[c][ch]
            rgb[3 * k + ch] = int(math.floor(val + 0.5))

here = os.path.dirname(os.path.abspath(__file__))


def write_png(path, width, height, rows, bit_depth, color_type):
    raw = b"".join(b"\x00" + r for r in rows)
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9))
    png += chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


write_png(os.path.join(here, "small_scene.rgb.png"), W, H,
          [bytes(rgb[3 * W * j: 3 * W * (j + 1)]) for j in range(H)], 8, 2)
write_png(os.path.join(here, "small_scene.instance.png"), W, H,
          [b"".join(struct.pack(">H", inst[j * W + i]) for i in range(W)) for j in range(H)], 16, 0)
write_png(os.path.join(here, "small_scene.ambiguous.png"), W, H,
          [bytes(ambiguous[W * j: W * (j + 1)]) for j in range(H)], 8, 0)
with open(os.path.join(here, "small_scene.depth.f32"), "wb") as f:
    f.write(struct.pack("<%df" % (W * H), *depth))
scene = {
    "comment": "Generated by make_golden.py; vertices in the Replica world (z up).",
    "width": W, "height": H, "fx": FX, "fy": FY, "cx": CX, "cy": CY, "near": NEAR, "far": FAR,
    "rotation": rotation, "translation": translation,
    "positions": positions, "colors": colors, "triangles": triangles, "instance_ids": ids,
}
with open(os.path.join(here, "small_scene.json"), "w") as f:
    json.dump(scene, f, indent=0)
hit = sum(1 for x in inst if x)
print("pixels hit:", hit, "of", W * H, "ids:", sorted(set(inst)), "ambiguous:", sum(1 for x in ambiguous if x))
