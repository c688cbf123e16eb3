#!/usr/bin/env python3
"""OpenCV side of bench/features, and the report.

Reads what examples/bench_features wrote into OUT (the working-size grey
photos as PGM, our keypoints/descriptors, our timings), runs OpenCV SIFT on
the same pixels on one thread with the same number of features, counts for
every photo pair the ratio-test matches consistent with the ground-truth
epipolar geometry (Sampson distance < 2 px, from the COLMAP model), times
8000 x 8000 matching, and prints the goal lines.

Pixel conventions: COLMAP's and ours put (0,0) at the top-left corner of the
top-left pixel; OpenCV puts it at that pixel's centre, so OpenCV keypoints get
+0.5 before the Sampson test.
"""
import argparse
import json
import os
import sys
import time

import cv2
import numpy as np


def quat_to_r(qw, qx, qy, qz):
    n = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw, qx, qy, qz = qw / n, qx / n, qy / n, qz / n
    return np.array([
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ])


def read_colmap(model_dir):
    cams = {}
    for line in open(os.path.join(model_dir, "cameras.txt")):
        if line.startswith("#") or not line.strip():
            continue
        p = line.split()
        cid, model, w, h = int(p[0]), p[1], int(p[2]), int(p[3])
        v = [float(x) for x in p[4:]]
        if model == "PINHOLE":
            fx, fy, cx, cy = v
        elif model in ("SIMPLE_PINHOLE", "SIMPLE_RADIAL", "RADIAL"):
            fx = fy = v[0]
            cx, cy = v[1], v[2]
        else:
            raise SystemExit(f"camera model {model} not handled")
        cams[cid] = (w, h, np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]]))
    images = {}
    lines = [l for l in open(os.path.join(model_dir, "images.txt")) if not l.startswith("#")]
    # Two lines per image: the pose line, then the (possibly empty) points line.
    i = 0
    while i < len(lines):
        p = lines[i].split()
        if len(p) >= 10:
            q = [float(x) for x in p[1:5]]
            t = np.array([float(x) for x in p[5:8]])
            name = os.path.splitext(p[9])[0]
            images[name] = (quat_to_r(*q), t, int(p[8]))
            i += 2
        else:
            i += 1
    return cams, images


def skew(t):
    return np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])


def fundamental(k1, r1, t1, k2, r2, t2):
    """F with x2^T F x1 = 0 for cam_from_world poses (x_cam = R x + t)."""
    r = r2 @ r1.T
    t = t2 - r @ t1
    e = skew(t) @ r
    return np.linalg.inv(k2).T @ e @ np.linalg.inv(k1)


def sampson(f, p1, p2):
    x1 = np.hstack([p1, np.ones((len(p1), 1))])
    x2 = np.hstack([p2, np.ones((len(p2), 1))])
    fx1 = x1 @ f.T
    ftx2 = x2 @ f
    e = np.sum(x2 * fx1, axis=1)
    den = fx1[:, 0] ** 2 + fx1[:, 1] ** 2 + ftx2[:, 0] ** 2 + ftx2[:, 1] ** 2
    return np.sqrt(e * e / den)


def ratio_matches(matcher, d1, d2, ratio=0.8):
    if len(d1) == 0 or len(d2) < 2:
        return np.zeros((0, 2), int)
    knn = matcher.knnMatch(d1, d2, k=2)
    out = [(m[0].queryIdx, m[0].trainIdx) for m in knn if len(m) == 2 and m[0].distance < ratio * m[1].distance]
    return np.array(out, int).reshape(-1, 2)


def load_ours(out, name, tag):
    kps = np.fromfile(os.path.join(out, f"{name}.{tag}.kps"), dtype="<f4").reshape(-1, 5)
    desc = np.fromfile(os.path.join(out, f"{name}.{tag}.desc"), dtype=np.uint8).reshape(-1, 128)
    return kps[:, :2].astype(np.float64), desc.astype(np.float32)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="bench/out/features")
    ap.add_argument("--data", default="../shared/data/sceaux")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--tags", default="ours", help="comma-separated runs of ours to report")
    ap.add_argument("--timing-only", action="store_true")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    tags = args.tags.split(",")
    ours = {t: json.load(open(os.path.join(args.out, f"{t}.json"))) for t in tags}
    main_tag = tags[0]
    photos = ours[main_tag]["photos"]
    names = [p["name"] for p in photos]

    # --- OpenCV SIFT, same pixels, same number of features, one thread.
    cv_times = {}
    cv_cpu = {}
    cv_feats = {}
    for p in photos:
        img = cv2.imread(os.path.join(args.out, p["name"] + ".pgm"), cv2.IMREAD_GRAYSCALE)
        sift = cv2.SIFT_create(nfeatures=int(p["features"]))
        best = float("inf")
        best_cpu = float("inf")
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            c0 = time.thread_time()
            kps, desc = sift.detectAndCompute(img, None)
            best_cpu = min(best_cpu, (time.thread_time() - c0) * 1e3)
            best = min(best, (time.perf_counter() - t0) * 1e3)
        cv_times[p["name"]] = best
        cv_cpu[p["name"]] = best_cpu
        pts = np.array([k.pt for k in kps], np.float64).reshape(-1, 2) + 0.5
        cv_feats[p["name"]] = (pts, desc if desc is not None else np.zeros((0, 128), np.float32))
        print(f"{p['name']}: ours {p['features']} features {p['time_ms']:.1f} ms wall {p['cpu_ms']:.1f} ms CPU | "
              f"OpenCV {len(kps)} features {best:.1f} ms wall {best_cpu:.1f} ms CPU | "
              f"ratio wall {p['time_ms'] / best:.3f} CPU {p['cpu_ms'] / best_cpu:.3f}", file=sys.stderr)
    if args.timing_only:
        json.dump(cv_times, open(os.path.join(args.out, "opencv_times.json"), "w"))
        return

    # --- Quality: verified ratio-test matches over all pairs.
    cams, images = read_colmap(os.path.join(args.data, "colmap"))
    matcher = cv2.BFMatcher(cv2.NORM_L2)
    sets = {"opencv": cv_feats}
    for t in tags:
        sets[t] = {n: load_ours(args.out, n, t) for n in names}
    scales = {p["name"]: p["scale"] for p in photos}

    def kmat(name):
        r, t, cid = images[name]
        k = cams[cid][2].copy()
        k[:2, :] *= scales[name]  # pixel-corner origin: scaling is a product
        return k, r, t

    verified = {s: 0 for s in sets}
    raw = {s: 0 for s in sets}
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            a, b = names[i], names[j]
            ka, ra, ta = kmat(a)
            kb, rb, tb = kmat(b)
            f = fundamental(ka, ra, ta, kb, rb, tb)
            row = []
            for s, feats in sets.items():
                (pa, da), (pb, db) = feats[a], feats[b]
                m = ratio_matches(matcher, da, db)
                ok = int(np.sum(sampson(f, pa[m[:, 0]], pb[m[:, 1]]) < 2.0)) if len(m) else 0
                verified[s] += ok
                raw[s] += len(m)
                row.append(f"{s} {ok}/{len(m)}")
            print(f"pair {a}-{b}: " + ", ".join(row), file=sys.stderr)
    for s in sets:
        print(f"verified matches {s}: {verified[s]} of {raw[s]} ratio-test matches", file=sys.stderr)

    # --- Matching 8000 x 8000 (OpenCV BFMatcher knn on float32 for reference).
    q = np.fromfile(os.path.join(args.out, "match_query.desc"), np.uint8).reshape(-1, 128).astype(np.float32)
    t = np.fromfile(os.path.join(args.out, "match_train.desc"), np.uint8).reshape(-1, 128).astype(np.float32)
    best = float("inf")
    n_cv = 0
    for _ in range(1):
        t0 = time.perf_counter()
        n_cv = len(ratio_matches(matcher, q, t))
        best = min(best, (time.perf_counter() - t0) * 1e3)
    m_ours = ours[main_tag].get("match", {"time_ms": float("nan"), "cpu_ms": float("nan"), "matches": 0})
    print(f"match {len(q)}x{len(t)}: ours {m_ours['time_ms']:.1f} ms ({m_ours['matches']} matches), "
          f"OpenCV BFMatcher {best:.1f} ms ({n_cv} matches)", file=sys.stderr)

    # --- Report. Goals use CPU time of the one working thread (ours:
    # CLOCK_THREAD_CPUTIME_ID, OpenCV: time.thread_time with
    # setNumThreads(1)): on a shared machine wall time mostly measures the
    # scheduler. Wall figures are printed beside them.
    n = len(photos)
    our_cpu = sum(p["cpu_ms"] for p in photos)
    our_wall = sum(p["time_ms"] for p in photos)
    cv_cpu_t = sum(cv_cpu.values())
    cv_wall = sum(cv_times.values())
    n_ours = sum(p["features"] for p in photos)
    n_cv_f = sum(len(cv_feats[x][0]) for x in names)
    mp = sum(p["width"] * p["height"] for p in photos) / 1e6
    print(f"SIFT, {n} photos of {mp / n:.2f} MP, one thread: ours {our_cpu / n:.1f} ms CPU ({our_wall / n:.1f} ms wall) per photo, "
          f"{n_ours} features; OpenCV {cv_cpu_t / n:.1f} ms CPU ({cv_wall / n:.1f} ms wall) per photo, {n_cv_f} features "
          f"({cv_cpu_t / mp:.0f} ms CPU per MP); ratio CPU {our_cpu / cv_cpu_t:.3f}, wall {our_wall / cv_wall:.3f}")
    for t_ in tags[1:]:
        tc = sum(p["cpu_ms"] for p in ours[t_]["photos"])
        nf = sum(p["features"] for p in ours[t_]["photos"])
        print(f"  variant {t_}: {tc / n:.1f} ms CPU per photo (ratio {tc / cv_cpu_t:.3f}), {nf} features, "
              f"verified matches {verified[t_]}")
    qual = verified[main_tag] / max(verified["opencv"], 1)
    print(f"verified matches (Sampson < 2 px, ratio 0.8), 45 pairs: ours {verified[main_tag]} of {raw[main_tag]}, "
          f"OpenCV {verified['opencv']} of {raw['opencv']} (ratio {qual:.3f})")
    print(f"matching {len(q)}x{len(t)} with the ratio test, one thread: ours {m_ours['cpu_ms']:.1f} ms CPU "
          f"({m_ours['time_ms']:.1f} ms wall), OpenCV BFMatcher knn {best:.1f} ms wall")
    # Each kernel asked for, side by side in the same run (ISA of this CPU).
    kernels = m_ours.get("kernels", [])
    print(f"matcher kernels on {m_ours.get('isa', '?')}:")
    for k in kernels:
        print(f"  {k['kernel']} (ran {k['ran']}): {k['cpu_ms']:.1f} ms CPU ({k['time_ms']:.1f} ms wall)")
    avx2 = next((k for k in kernels if k["ran"] == "avx2"), None)
    ratio = our_cpu / cv_cpu_t
    goals = [
        ("sift_time_ratio_vs_opencv", ratio, 0.5, ratio <= 0.5),
        ("verified_matches_ratio_vs_opencv", qual, 1.0, qual >= 1.0),
        ("match_8000x8000_ms", m_ours["cpu_ms"], 60, m_ours["cpu_ms"] <= 60),
    ]
    if avx2 is not None:
        goals.append(("match_8000x8000_avx2_ms", avx2["cpu_ms"], 60, avx2["cpu_ms"] <= 60))
    for name, value, target, met in goals:
        print(f"goal {name} {value:.3f} {target} {'met' if met else 'missed'}")


if __name__ == "__main__":
    main()
