"""Embree side of bench/rays: casts the same rays on the same mesh as ours.

usage: rays_embree.py MESH.ply RAYS.bin REPEAT [DISTS_OUT]
Prints one JSON object: best time, rays/s, hits. Reads only the PLY layout
the bench generator writes (binary LE, float x y z, uchar-count uint faces).
"""
import json
import sys
import time

import numpy as np
from embreex import rtcore_scene, mesh_construction


def read_ply(path):
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().split("\n")
    nv = nf = 0
    for line in header:
        w = line.split()
        if w[:2] == ["element", "vertex"]:
            nv = int(w[2])
        if w[:2] == ["element", "face"]:
            nf = int(w[2])
    assert "property float x" in header, "bench meshes are float PLY"
    v = np.frombuffer(data, dtype="<f4", count=3 * nv, offset=end).reshape(nv, 3)
    face_dt = np.dtype([("n", "u1"), ("i", "<u4", (3,))])
    f = np.frombuffer(data, dtype=face_dt, count=nf, offset=end + 12 * nv)
    assert (f["n"] == 3).all()
    return np.ascontiguousarray(v), np.ascontiguousarray(f["i"].astype(np.int32))


def read_rays(path):
    data = open(path, "rb").read()
    n = int(np.frombuffer(data, dtype="<u4", count=1)[0])
    r = np.frombuffer(data, dtype="<f4", count=6 * n, offset=4).reshape(n, 6)
    return np.ascontiguousarray(r[:, :3]), np.ascontiguousarray(r[:, 3:])


def main():
    mesh, rays, repeat = sys.argv[1], sys.argv[2], int(sys.argv[3])
    v, f = read_ply(mesh)
    o, d = read_rays(rays)
    t = time.perf_counter()
    scene = rtcore_scene.EmbreeScene()
    mesh_construction.TriangleMesh(scene, v, f)
    scene.run(o[:1], d[:1])  # commit (build) the scene
    build = time.perf_counter() - t
    best = float("inf")
    dist = None
    for _ in range(repeat):
        t = time.perf_counter()
        dist = scene.run(o, d, query="DISTANCE")
        best = min(best, time.perf_counter() - t)
    hits = dist < 1e30
    if len(sys.argv) > 4:
        out = np.where(hits, dist, np.inf).astype("<f4")
        out.tofile(sys.argv[4])
    print(json.dumps({"rays": len(o), "seconds": best, "mrays_per_s": len(o) / best / 1e6,
                      "hits": int(hits.sum()), "build_s": build}))


if __name__ == "__main__":
    main()
