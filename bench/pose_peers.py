"""Peers of bench/pose: PoseLib and pycolmap on the problems our example wrote,
then the comparison table and the goal lines. Usage: pose_peers.py OUT_DIR."""

import json
import os
import sys
import time

import numpy as np
import poselib
import pycolmap

OUT = sys.argv[1] if len(sys.argv) > 1 else "bench/out"

# Accuracy "equal or better" with a tolerance for sampling noise on 20
# problems per configuration; time must be at most 1.0x the peer.
ACC_TOLERANCE = 1.05
TIME_TARGET = 1.0
SUCCESS_ROT_DEG = 1.0
SUCCESS_POS_M = 0.5
SUCCESS_FOCAL = 0.05
POSELIB_NATIVE_US = {"p3p": 0.25, "p4pf": 2.3}


def load_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def rot_err_deg(ra, rb):
    c = (np.trace(ra.T @ rb) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def centre(r, t):
    return -r.T @ t


def quat_to_r(q):  # w x y z
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def run_poselib(p, x2, x3, defaults=False):
    cam = {"model": "SIMPLE_PINHOLE", "width": p["width"], "height": p["height"],
           "params": [p["focal"], p["width"] / 2.0, p["height"] / 2.0]}
    s = p["settings"]
    ropt = {"max_reproj_error": s["max_error_px"], "seed": p["id"]}
    if not defaults:
        ropt.update({"success_prob": s["confidence"], "min_iterations": s["min_iterations"],
                     "max_iterations": s["max_iterations"], "dyn_num_trials_mult": 1.0})
    t0, c0 = time.perf_counter(), time.thread_time()
    pose, info = poselib.estimate_absolute_pose(x2, x3, cam, ropt, {})
    dt, dc = time.perf_counter() - t0, time.thread_time() - c0
    return {"ok": True, "R": quat_to_r(pose.q), "t": np.array(pose.t), "focal": p["focal"], "seconds": dt, "cpu": dc,
            "iterations": info["iterations"], "inliers": info["num_inliers"]}


def run_pycolmap(p, x2, x3):
    w, h = p["width"], p["height"]
    f0 = p["focal"] if p["known_focal"] else 1.2 * max(w, h)
    cam = pycolmap.Camera(model="SIMPLE_PINHOLE", width=w, height=h, params=[f0, w / 2.0, h / 2.0])
    s = p["settings"]
    eo = pycolmap.AbsolutePoseEstimationOptions()
    eo.estimate_focal_length = not p["known_focal"]
    eo.ransac.max_error = s["max_error_px"]
    eo.ransac.confidence = s["confidence"]
    eo.ransac.min_num_trials = s["min_iterations"]
    eo.ransac.max_num_trials = s["max_iterations"]
    eo.ransac.dyn_num_trials_multiplier = 1.0
    eo.ransac.random_seed = p["id"]
    ro = pycolmap.AbsolutePoseRefinementOptions()
    ro.refine_focal_length = not p["known_focal"]
    t0, c0 = time.perf_counter(), time.thread_time()
    r = pycolmap.estimate_and_refine_absolute_pose(x2, x3, cam, eo, ro)
    dt, dc = time.perf_counter() - t0, time.thread_time() - c0
    if r is None:
        return {"ok": False, "seconds": dt, "cpu": dc}
    cfw = r["cam_from_world"]
    return {"ok": True, "R": np.array(cfw.rotation.matrix()), "t": np.array(cfw.translation),
            "focal": float(cam.params[0]), "seconds": dt, "cpu": dc, "iterations": None, "inliers": int(r["num_inliers"])}


def errors(p, res):
    if not res["ok"]:
        return (np.inf, np.inf, np.inf)
    rt = np.array(p["rotation"]).reshape(3, 3)
    tt = np.array(p["translation"])
    dr = rot_err_deg(res["R"], rt)
    dp = float(np.linalg.norm(centre(res["R"], res["t"]) - centre(rt, tt)))
    df = abs(res["focal"] - p["focal"]) / p["focal"]
    return (dr, dp, df)


def main():
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    problems = load_jsonl(os.path.join(OUT, "problems.jsonl"))
    ours_raw = {r["id"]: r for r in load_jsonl(os.path.join(OUT, "ours.jsonl"))}
    with open(os.path.join(OUT, "ours_minimal.json")) as f:
        minimal = json.load(f)

    rows = {}  # (known, n, outliers) -> method -> list of (errors, seconds)
    for p in problems:
        x2 = np.ascontiguousarray(p["points2d"], dtype=np.float64)
        x3 = np.ascontiguousarray(p["points3d"], dtype=np.float64)
        key = (p["known_focal"], p["n"], p["outlier_ratio"])
        o = ours_raw[p["id"]]
        ours = {"ok": o["ok"], "R": np.array(o["rotation"]).reshape(3, 3), "t": np.array(o["translation"]),
                "focal": o["focal"], "seconds": o["seconds"], "cpu": o["cpu_seconds"]}
        results = {"ours": ours}
        if p["known_focal"]:
            results["poselib"] = run_poselib(p, x2, x3)
            results["poselib(defaults)"] = run_poselib(p, x2, x3, defaults=True)
        results["pycolmap"] = run_pycolmap(p, x2, x3)
        for name, res in results.items():
            rows.setdefault(key, {}).setdefault(name, []).append((errors(p, res), res["cpu"], res["seconds"]))

    def stats(lst, known):
        errs = np.array([e for e, _, _ in lst])
        secs = np.array([s for _, s, _ in lst])
        wall = np.array([w for _, _, w in lst])
        ok = (errs[:, 0] < SUCCESS_ROT_DEG) & (errs[:, 1] < SUCCESS_POS_M)
        if not known:
            ok &= errs[:, 2] < SUCCESS_FOCAL
        return {"success": float(ok.mean()), "rot": float(np.median(errs[:, 0])), "pos": float(np.median(errs[:, 1])),
                "focal": float(np.median(errs[:, 2])), "ms": float(np.median(secs) * 1e3),
                "wall_ms": float(np.median(wall) * 1e3)}

    print()
    print("bench/pose: 1 px Gaussian noise, uniform outliers, 1600x1200, %s problems per row; "
          "same RANSAC settings for all (threshold %.1f px, confidence %.4f, min %d / max %d iterations, "
          "no dynamic multiplier); PoseLib(defaults) = its own defaults (min 1000 iterations, x3 multiplier); "
          "times are medians per robust estimation, single thread: ms = CPU time of the calling thread "
          "(the machine is shared), wall = wall clock"
          % ("/".join(sorted({str(len(v["ours"])) for v in rows.values()})), problems[0]["settings"]["max_error_px"],
             problems[0]["settings"]["confidence"], problems[0]["settings"]["min_iterations"],
             problems[0]["settings"]["max_iterations"]))
    hdr = "%-7s %5s %5s  %-18s %8s %10s %10s %9s %9s %9s" % ("focal", "n", "outl", "method", "success", "rot[deg]", "pos[m]", "focal[%]", "ms", "wall[ms]")
    print(hdr)
    print("-" * len(hdr))
    table = {}
    for key in sorted(rows, key=lambda k: (not k[0], k[1], k[2])):
        known, n, outl = key
        for name, lst in rows[key].items():
            s = stats(lst, known)
            table[(key, name)] = s
            print("%-7s %5d %4d%%  %-18s %7.0f%% %10.4f %10.4f %9.3f %9.2f %9.2f" % (
                "known" if known else "unknown", n, round(outl * 100), name, s["success"] * 100, s["rot"], s["pos"],
                s["focal"] * 100 if not known else float("nan"), s["ms"], s["wall_ms"]))
    print()
    print("minimal solvers alone (ours, native Rust, mean CPU time per call on random instances):")
    print("  P3P  %.3f us (%.2f solutions)   PoseLib native (quoted) %.2f us   ratio %.2f" % (
        minimal["p3p_us"], minimal["p3p_solutions"], POSELIB_NATIVE_US["p3p"], minimal["p3p_us"] / POSELIB_NATIVE_US["p3p"]))
    print("  P4Pf %.3f us (%.2f solutions)   PoseLib native (quoted) %.2f us   ratio %.2f" % (
        minimal["p4pf_us"], minimal["p4pf_solutions"], POSELIB_NATIVE_US["p4pf"], minimal["p4pf_us"] / POSELIB_NATIVE_US["p4pf"]))
    print("  DLT (100 points) %.2f us, Tsai linear stage (20 points) %.2f us" % (minimal["dlt100_us"], minimal["tsai_linear20_us"]))
    print("  (PoseLib's solvers are not timed from Python: a call's binding overhead is several us, more than the solver.)")
    print()

    def ratio(a, b):
        if b == 0:
            return 1.0 if a == 0 else float("inf")
        return a / b

    goals = []
    for key in sorted(rows, key=lambda k: (not k[0], k[1], k[2])):
        known, n, outl = key
        peer = "poselib" if known else "pycolmap"
        tag = "%s_%d_%dpct" % ("known" if known else "unknownf", n, round(outl * 100))
        o, q = table[(key, "ours")], table[(key, peer)]
        goals.append(("pose_time_ratio_vs_%s_%s" % (peer, tag), ratio(o["ms"], q["ms"]), TIME_TARGET))
        goals.append(("pose_rot_err_ratio_vs_%s_%s" % (peer, tag), ratio(o["rot"], q["rot"]), ACC_TOLERANCE))
        goals.append(("pose_pos_err_ratio_vs_%s_%s" % (peer, tag), ratio(o["pos"], q["pos"]), ACC_TOLERANCE))
        if not known:
            goals.append(("pose_focal_err_ratio_vs_%s_%s" % (peer, tag), ratio(o["focal"], q["focal"]), ACC_TOLERANCE))
        # Success rate: ours must not fail more often (ratio of failure shares).
        goals.append(("pose_success_vs_%s_%s" % (peer, tag), o["success"] - q["success"], 0.0))
    for name, value, target in goals:
        if name.startswith("pose_success"):
            met = value >= target
        else:
            met = value <= target
        print("goal %s %.3f %.2f %s" % (name, value, target, "met" if met else "missed"))


if __name__ == "__main__":
    main()
