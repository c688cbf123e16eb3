"""Driver of bench/rays: ours (examples/bench_rays) against Embree (embreex),
same meshes, same rays, one core and all cores, then the goal lines."""
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from embreex import rtcore_scene, mesh_construction

sys.path.insert(0, os.path.dirname(__file__))
from rays_embree import read_ply, read_rays  # noqa: E402

BIN = "target/release/examples/bench_rays"
OUT = "bench/out"
REPEAT = 3
CORES = os.cpu_count() or 1


def ours_cast(mesh, rays):
    dists = f"{OUT}/ours_dists.f32"
    threads = ["1"] + ([str(CORES)] if CORES > 1 else [])
    out = subprocess.run([BIN, "cast", mesh, rays, str(REPEAT), dists, *threads],
                         check=True, capture_output=True, text=True).stdout
    runs = {json.loads(l)["threads"]: json.loads(l) for l in out.splitlines() if l.strip()}
    return runs, np.fromfile(dists, dtype="<f4")


def embree_cast(scene, o, d, threads):
    best = float("inf")
    dist = None
    chunks = np.array_split(np.arange(len(o)), threads)
    for _ in range(REPEAT):
        t = time.perf_counter()
        if threads == 1:
            dist = scene.run(o, d, query="DISTANCE")
        else:
            with ThreadPoolExecutor(threads) as ex:
                parts = list(ex.map(lambda c: scene.run(o[c], d[c], query="DISTANCE"), chunks))
            dist = np.concatenate(parts)
        best = min(best, time.perf_counter() - t)
    return best, np.where(dist < 1e30, dist, np.inf).astype(np.float32)


def agreement(a, b):
    both = np.isfinite(a) & np.isfinite(b)
    same_miss = ~np.isfinite(a) & ~np.isfinite(b)
    with np.errstate(invalid="ignore"):
        close = both & (np.abs(a - b) <= 1e-3 * np.maximum(1.0, np.abs(b)))
    return float((close | same_miss).mean())


def isa():
    """The CPU's model and vector extensions, as /proc/cpuinfo names them."""
    try:
        info = open("/proc/cpuinfo").read()
    except OSError:
        return "unknown"
    model = next((l.split(":", 1)[1].strip() for l in info.splitlines() if l.startswith("model name")), "?")
    flags = set(next((l.split(":", 1)[1].split() for l in info.splitlines() if l.startswith("flags")), []))
    ext = [f for f in ["sse4_2", "avx", "avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512_vnni"] if f in flags]
    kernels = "AVX2+FMA" if {"avx2", "fma"} <= flags else "scalar"
    return f"{model}; {' '.join(ext)}; AVX-512 {'yes' if 'avx512f' in flags else 'no'}; our traversal kernels: {kernels}"


def main():
    rays = f"{OUT}/rays.bin"
    o, d = read_rays(rays)
    load = os.getloadavg()[0]
    print(f"load average {load:.1f} on {CORES} cores (other builds share the machine: absolute"
          " figures are noisy; the ratios are measured side by side)")
    print(f"isa: {isa()}")
    print(f"machine: {CORES} cores; rays: {len(o)} primary rays of 4 cameras (512x384), 8x8 tile order")
    goals = []
    for label in ["1M", "4M"]:
        mesh = f"{OUT}/terrain_{label}.ply"
        v, f = read_ply(mesh)
        t = time.perf_counter()
        scene = rtcore_scene.EmbreeScene()
        mesh_construction.TriangleMesh(scene, v, f)
        scene.run(o[:1], d[:1])
        e_build = time.perf_counter() - t
        runs, ours_d = ours_cast(mesh, rays)
        e1, emb_d = embree_cast(scene, o, d, 1)
        eall = embree_cast(scene, o, d, CORES)[0] if CORES > 1 else e1
        n = len(o)
        o1 = runs[1]["mrays_per_s"]
        oall = runs.get(CORES, runs[1])["mrays_per_s"]
        em1, emall = n / e1 / 1e6, n / eall / 1e6
        print(f"[{label}: {len(f)} triangles] embree scene build (python, incl. copy) {e_build:.2f} s")
        print(f"  1 core : ours {o1:.3f} Mrays/s  embree {em1:.3f} Mrays/s  ratio {o1 / em1:.3f}")
        print(f"  {CORES} cores: ours {oall:.3f} Mrays/s  embree {emall:.3f} Mrays/s  ratio {oall / emall:.3f}"
              "  (embree: python threads over embreex.run)")
        print(f"  hits: ours {int(np.isfinite(ours_d).sum())} embree {int(np.isfinite(emb_d).sum())};"
              f" same result (miss/miss or distance within 1e-3): {100 * agreement(ours_d, emb_d):.3f} %")
        goals.append((f"rays_per_core_ratio_vs_embree_{label}", o1 / em1, 1.0, ">="))
        goals.append((f"rays_all_cores_ratio_vs_embree_{label}", oall / emall, 1.0, ">="))
        del scene
    misc = json.loads(subprocess.run([BIN, "misc", f"{OUT}/terrain_4M.ply"], check=True,
                                     capture_output=True, text=True).stdout)
    print(f"[4M] PLY load {misc['load_s']:.3f} s (median of 3); BVH build {misc['build_s']:.3f} s"
          f" ({misc['build_threads']} threads); 160x120 range map, 1 core {misc['depth_160x120_ms']:.2f} ms"
          f" (median of 30, {misc['depth_foreground']} foreground px)")
    goals.append(("depth_map_160x120_4M_ms_one_core", misc["depth_160x120_ms"], 5.0, "<="))
    goals.append(("ply_load_4M_s", misc["load_s"], 1.5, "<="))
    goals.append(("bvh_build_4M_s", misc["build_s"], 3.0, "<="))
    for name, value, target, op in goals:
        met = value >= target if op == ">=" else value <= target
        print(f"goal {name} {value:.3f} {target} {'met' if met else 'missed'}")


if __name__ == "__main__":
    main()
