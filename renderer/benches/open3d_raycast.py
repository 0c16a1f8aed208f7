#!/usr/bin/env python3
"""Open3D's CPU ray caster (`RaycastingScene`, Embree) on a ReplicaSSG scene, for comparison with
`replica-ssg render` (renderer/benches/README.md explains how to run both side by side).

Reads `<scene>/habitat/mesh_semantic.ply` (quads with `object_id`) and `<scene>/mesh.ply`
(quads with vertex colours), splits every quad (a, b, c, d) into (a, b, c) and (a, c, d) as our
renderer does, and casts one ray per pixel centre for the first N poses of
`<scene>/sequence/frame-XXXXXX.pose.txt` (camera-to-world, OpenCV camera) with the intrinsics of
`<scene>/sequence/_info.txt`. Frames per second are printed for three output sets:

- `depth+primitive`: z-depth and the hit triangle (the ray cast alone);
- `depth+instance`: the same plus the per-pixel instance id (triangle -> object_id lookup);
- `rgb(vertex)+depth+instance`: plus a second ray cast into `mesh.ply` and the barycentric
  interpolation of its vertex colours (the nearest analogue of our vertex-colour pass; Open3D has
  no PTex shading).

Usage: python3 open3d_raycast.py SCENE_DIR [--frames 30] [--threads N]
Needs: pip install open3d-cpu numpy
"""

import argparse
import pathlib
import time

import numpy as np
import open3d as o3d

PLY_TYPES = {
    "char": "i1", "uchar": "u1", "short": "<i2", "ushort": "<u2", "int": "<i4", "uint": "<u4",
    "float": "<f4", "double": "<f8", "int8": "i1", "uint8": "u1", "int16": "<i2",
    "uint16": "<u2", "int32": "<i4", "uint32": "<u4", "float32": "<f4", "float64": "<f8",
}


def read_quad_ply(path):
    """Vertices (n x 3 float32), colours (n x 3 uint8 or None), quads (m x 4), object ids or None."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert "format binary_little_endian 1.0" in header, f"{path}: binary little endian expected"
    elements, current = [], None
    for line in header:
        words = line.split()
        if words[:1] == ["element"]:
            current = (words[1], int(words[2]), [])
            elements.append(current)
        elif words[:1] == ["property"]:
            current[2].append(words[1:])
    offset = end
    vertices = colours = quads = ids = None
    for name, count, props in elements:
        if name == "vertex":
            dtype = np.dtype([(p[1], PLY_TYPES[p[0]]) for p in props])
            v = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            offset += dtype.itemsize * count
            vertices = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float32)
            if "red" in dtype.names:
                colours = np.stack([v["red"], v["green"], v["blue"]], axis=1)
        elif name == "face":
            fields = []
            for p in props:
                if p[0] == "list":
                    assert p[1] in ("uchar", "uint8"), f"{path}: uchar list counts expected"
                    fields += [("count", "u1"), ("indices", PLY_TYPES[p[2]], (4,))]
                else:
                    fields.append((p[1], PLY_TYPES[p[0]]))
            dtype = np.dtype(fields)
            f = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            offset += dtype.itemsize * count
            assert (f["count"] == 4).all(), f"{path}: quads expected"
            quads = f["indices"].astype(np.uint32)
            if "object_id" in dtype.names:
                ids = f["object_id"].astype(np.uint32)
    return vertices, colours, quads, ids


def triangles_of(quads):
    a, b, c, d = quads[:, 0], quads[:, 1], quads[:, 2], quads[:, 3]
    tri = np.empty((2 * len(quads), 3), dtype=np.uint32)
    tri[0::2] = np.stack([a, b, c], axis=1)
    tri[1::2] = np.stack([a, c, d], axis=1)
    return tri


def read_info(path):
    info = {}
    for line in path.read_text().splitlines():
        key, _, value = line.partition(" = ")
        info[key] = value
    k = [float(x) for x in info["m_calibrationColorIntrinsic"].split()]
    width, height = int(info["m_colorWidth"]), int(info["m_colorHeight"])
    return width, height, np.array([[k[0], 0, k[2]], [0, k[5], k[6]], [0, 0, 1]])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene", type=pathlib.Path)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--threads", type=int, default=0, help="0 = all cores")
    args = parser.parse_args()
    scene = args.scene
    t0 = time.perf_counter()
    sv, _, sq, sids = read_quad_ply(scene / "habitat/mesh_semantic.ply")
    cv, ccol, cq, _ = read_quad_ply(scene / "mesh.ply")
    sem_tris, col_tris = triangles_of(sq), triangles_of(cq)
    tri_ids = np.repeat(sids, 2)
    semantic = o3d.t.geometry.RaycastingScene(nthreads=args.threads)
    semantic.add_triangles(o3d.core.Tensor(sv), o3d.core.Tensor(sem_tris))
    colour = o3d.t.geometry.RaycastingScene(nthreads=args.threads)
    colour.add_triangles(o3d.core.Tensor(cv), o3d.core.Tensor(col_tris))
    ccol_f = ccol.astype(np.float32)
    print(f"open3d {o3d.__version__}: {len(sq)} semantic quads, {len(cq)} colour quads, "
          f"loaded in {time.perf_counter() - t0:.2f} s")

    seq = scene / "sequence"
    width, height, k = read_info(seq / "_info.txt")
    poses = sorted(seq.glob("frame-*.pose.txt"))[: args.frames]
    assert poses, f"{seq}: no pose.txt files (run replica-ssg render --poses-only first)"
    # Pixel centres (i + 0.5, j + 0.5), as our renderer samples them.
    u, v = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    camera_dirs = np.stack([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1],
                            np.ones_like(u)], axis=-1).reshape(-1, 3)
    ray_sets = []
    for pose_path in poses:
        m = np.loadtxt(pose_path).reshape(4, 4)
        dirs = camera_dirs @ m[:3, :3].T  # z component 1 in the camera: t_hit is z-depth
        origin = np.broadcast_to(m[:3, 3], dirs.shape)
        ray_sets.append(o3d.core.Tensor(np.concatenate([origin, dirs], axis=1).astype(np.float32)))
    print(f"{len(poses)} poses, {width} x {height}")

    def run(label, body):
        body(ray_sets[0])  # warm-up
        start = time.perf_counter()
        for rays in ray_sets:
            body(rays)
        seconds = time.perf_counter() - start
        print(f"{label:30s} {len(ray_sets) / seconds:6.2f} frames/s "
              f"({1000 * seconds / len(ray_sets):.1f} ms per frame)")

    def depth_primitive(rays):
        hit = semantic.cast_rays(rays)
        depth = hit["t_hit"].numpy()
        depth = np.where(np.isfinite(depth), depth, 0.0).astype(np.float32)
        return depth, hit["primitive_ids"].numpy()

    def depth_instance(rays):
        depth, prim = depth_primitive(rays)
        hit = prim != o3d.t.geometry.RaycastingScene.INVALID_ID
        ids = np.zeros(prim.shape, dtype=np.uint32)
        ids[hit] = tri_ids[prim[hit]]
        return depth, ids

    def rgb_depth_instance(rays):
        depth, ids = depth_instance(rays)
        hit = colour.cast_rays(rays)
        prim = hit["primitive_ids"].numpy()
        uv = hit["primitive_uvs"].numpy()
        ok = prim != o3d.t.geometry.RaycastingScene.INVALID_ID
        rgb = np.zeros((len(prim), 3), dtype=np.uint8)
        corners = col_tris[prim[ok]]
        w1, w2 = uv[ok, 0:1], uv[ok, 1:2]
        c = ccol_f[corners[:, 0]] * (1 - w1 - w2) + ccol_f[corners[:, 1]] * w1 + ccol_f[corners[:, 2]] * w2
        rgb[ok] = np.clip(c + 0.5, 0, 255).astype(np.uint8)
        return rgb, depth, ids

    run("depth+primitive", depth_primitive)
    run("depth+instance", depth_instance)
    run("rgb(vertex)+depth+instance", rgb_depth_instance)


if __name__ == "__main__":
    main()
