"""3D multi-goal inspection planning with covering spaces (thesis A5, issue 17 items 7–8).

Four meshes at A5's sizes (about 2.5k, 11k, 27k and 113k tetrahedra) on two seeded city scenes
(:func:`~formulations.inspection3d.scene.city_scene`; A5's scenes are not published, so every number
here is an **analogue**: our scenes, our Kuhn voxel meshes instead of TetGen, our machine).  Per mesh,
in a fresh process (so the peak memory is the mesh's own):

* construction times beside A5 Table II / III: tetrahedral mesh, PRM, 10 covering spaces, and the
  point → tetrahedron query (kd-tree + walk, 100,000 random points; A5: 94 μs per exhaustive query);
* the graph SOM on the full covering spaces: seconds per epoch and the path length after 20/40/60
  epochs beside Table III (lengths 38.6 → 27.3 and 35.2 → 26.3 on A5's 27k/113k graphs);
* the exact covering tour (``highs-cover``) on the covering spaces sampled to ``k`` nodes each, with
  the SOM and ``cover-local`` on the same sampled groups (so the gap is to the proven optimum of the
  same problem);
* peak resident memory (``ru_maxrss``) of the process.

Every path is verified by :meth:`Inspection3D.verify` (exact view-cone occlusion tests, not the
covering tables).  The anchor of the time ratios is the tetrahedral mesh's time of the same run.

Usage: ``python benchmarks/bench_inspection3d.py [--quick]``; writes ``benchmarks/results/inspection3d.md``.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import resource
import time
from pathlib import Path

import numpy as np

from formulations.inspection3d import Inspection3D, city_scene, covering_space, covering_spaces, voxel_mesh
from formulations.inspection3d.occlusion import sees_object

RESULTS = Path(__file__).resolve().parent / "results" / "inspection3d.md"

#: A5 Table II (triangles, tetrahedra, mesh ms, 10 covering spaces ms) and Table III (PRM s, SOM
#: minutes at 20/40/60 epochs, lengths after 40/60 epochs), digest_003.md §6
TABLE2 = {"Scene 1": (1280, 2538, 90, 33), "Scene 2": (1280, 10852, 351, 46),
          "Scene 3": (2444, 27071, 809, 271), "Scene 4": (2444, 113505, 3705, 746)}
TABLE3 = {"Scene 3": (0.7, (0.6, 1.1, 1.4), (38.6, 27.3)), "Scene 4": (2.8, (3.3, 6.5, 8.4), (35.2, 26.3))}

SCENES = {  # name: (city_scene kwargs, voxel size)
    "Scene 1": (dict(size=(12, 12, 3), n_buildings=7, n_objects=10, seed=11), 1.0),
    "Scene 2": (dict(size=(12, 12, 3), n_buildings=7, n_objects=10, seed=11), (0.5, 0.5, 1.0)),
    "Scene 3": (dict(size=(30, 30, 6), n_buildings=14, n_objects=10, seed=1), 1.0),
    "Scene 4": (dict(size=(30, 30, 6), n_buildings=14, n_objects=10, seed=1), (0.5, 0.5, 1.0)),
}
RHO = 3.0


def completeness(problem, n_objects=4, n_test=120, seed=0):
    """Share of the brute-force covering tetrahedra (interior samples see the object by the exact
    cone test) that the covering space misses, on a random sample of in-range tetrahedra."""
    m, s = problem.mesh, problem.scene
    rng = np.random.default_rng(seed)
    tri, cent = s.triangle_points, m.centroids
    lost, sound = [], True
    for tid, obj in list(zip(s.objects, s.object_points))[:n_objects]:
        ours = covering_space(m, obj, RHO, connected=False)
        in_range = np.flatnonzero(np.linalg.norm(m.corners[:, :, None] - obj[None, None], axis=3).max((1, 2)) <= RHO)
        test = rng.choice(in_range, min(n_test, len(in_range)), replace=False)
        samples = 0.9 * m.corners + 0.1 * cent[:, None]
        brute = np.array([e for e in test if all(sees_object(x, obj, tri, RHO, exclude=[tid])
                                                 for x in [cent[e], *samples[e]])], int)
        sound &= bool(np.isin(np.intersect1d(ours, test), brute).all())
        if len(brute):
            lost.append(1 - np.isin(brute, ours).mean())
    return float(np.mean(lost)) if lost else float("nan"), sound


def best_of(repeats, fn):
    """Shortest wall-clock time of ``repeats`` fresh runs (the machine is shared)."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def exact_target(quick, queue):
    """Issue 17's target: the exact covering tour with 20 objects on a ~4k-node roadmap in <= 120 s."""
    scene = city_scene(size=(14, 14, 4), n_buildings=8, n_objects=20, seed=11)
    p = Inspection3D(scene, RHO, voxel_size=1.0, covering_samples=5 if quick else 10)
    t = time.perf_counter()
    ex = p.solve("highs-cover", time_limit=120)
    took = time.perf_counter() - t
    som = p.solve("graph-som", seed=0)
    queue.put({"nodes": p.roadmap.n_nodes, "objects": 20, "k": p.covering_samples, "status": str(ex.status),
               "objective": ex.objective, "bound": ex.bound, "gap": ex.gap, "seconds": took,
               "verified": bool(ex.verdict and ex.verdict.feasible), "som": som.objective, "message": ex.message})


def run_scene(name, quick, queue):
    kwargs, h = SCENES[name]
    epochs = 20 if quick else 60
    samples = 5 if quick else 10
    row = {"name": name}
    scene = city_scene(**kwargs)
    row["triangles"] = scene.n_triangles
    p = Inspection3D(scene, RHO, voxel_size=h)
    row["mesh_s"] = best_of(3, lambda: voxel_mesh(scene, h))
    mesh = p.mesh
    row["tets"] = mesh.n_tets
    row["quality"] = float(mesh.quality().min())
    t = time.perf_counter()
    rm = p.roadmap
    row["prm_s"] = time.perf_counter() - t
    row["nodes"], row["edges"], row["dropped"] = rm.n_nodes, rm.n_edges, len(rm.dropped)
    row["cover_s"] = best_of(3, lambda: covering_spaces(mesh, scene, RHO))
    cs = p.covering
    row["sizes"] = cs.sizes
    rng = np.random.default_rng(0)
    lo, hi = scene.bounds
    pts = lo + rng.random((100000, 3)) * (hi - lo)
    mesh.locate(pts[:10])
    t = time.perf_counter()
    mesh.locate(pts)
    row["query_us"] = (time.perf_counter() - t) / len(pts) * 1e6
    if mesh.n_tets < 20000:
        row["lost"], row["sound"] = completeness(p)
    som = p.solve("graph-som", seed=0, epochs=epochs, record=(20, 40, 60))
    row["som_verified"] = som.verdict.feasible
    row["som_epoch_s"] = float(np.mean(som.metrics["epoch_seconds"]))
    row["som_lengths"] = {e: som.metrics["recorded"].get(e) for e in (20, 40, 60)}
    row["som_best"] = som.objective
    row["som_epochs"] = len(som.metrics["lengths_by_epoch"])
    q = Inspection3D(scene, RHO, voxel_size=h, covering_samples=samples)
    q._cache.update({k: p._cache[k] for k in ("mesh", "roadmap", "covering")})
    t = time.perf_counter()
    ex = q.solve("highs-cover", time_limit=120 if not quick else 30)
    row["exact_s"] = time.perf_counter() - t
    row["exact"] = (str(ex.status), ex.objective, ex.bound, ex.gap, ex.verdict.feasible if ex.verdict else None)
    row["som_sampled"] = q.solve("graph-som", seed=0, epochs=epochs).objective
    row["local_sampled"] = q.solve("cover-local", seed=0).objective
    row["samples"] = samples
    row["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    queue.put(row)


def fmt(x, spec=".3g"):
    return "—" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, spec)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    quick = args.quick or os.environ.get("NAVOPT_QUICK") == "1"
    names = ["Scene 1", "Scene 2"] if quick else list(SCENES)
    ctx = mp.get_context("spawn")
    rows = []
    for name in names:
        queue = ctx.Queue()
        proc = ctx.Process(target=run_scene, args=(name, quick, queue))
        proc.start()
        rows.append(queue.get())
        proc.join()
        print(rows[-1], flush=True)
    queue = ctx.Queue()
    proc = ctx.Process(target=exact_target, args=(quick, queue))
    proc.start()
    target = queue.get()
    proc.join()
    print(target, flush=True)
    load = open("/proc/loadavg").read().split()[:3]
    out = ["# 3D inspection planning with covering spaces (thesis A5) — analogue", "",
           f"Machine load (1/5/15 min) at the end: {' '.join(load)}; one process per mesh, single-threaded; "
           f"ρ = {RHO} m; {'quick mode' if quick else 'full protocol'}.  A5's scenes are not published: ours are "
           "seeded `city_scene`s (unit-cell tessellation, 10 random wall/roof object triangles) and our mesh is "
           "the Kuhn voxel mesh, not TetGen — every row is an **analogue** (A5 ran on one 3.4 GHz i7 core).", "",
           "## Construction (beside A5 Table II)", "",
           "| scene | triangles (A5) | tetrahedra (A5) | min quality | mesh ms (A5) | PRM s | nodes / edges / dropped "
           "| 10 covering spaces ms, best of 3 (A5) | ratio to A5 | covering ms / mesh ms | query μs (A5 94, exhaustive) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        a = TABLE2[r["name"]]
        out.append(f"| {r['name']} | {r['triangles']} ({a[0]}) | {r['tets']} ({a[1]}) | {r['quality']:.2f} | "
                   f"{1e3 * r['mesh_s']:.0f} ({a[2]}) | {r['prm_s']:.2f} | {r['nodes']} / {r['edges']} / {r['dropped']} | "
                   f"{1e3 * r['cover_s']:.0f} ({a[3]}) | {1e3 * r['cover_s'] / a[3]:.2f}× | "
                   f"{r['cover_s'] / r['mesh_s']:.2f} | {r['query_us']:.1f} |")
    out += ["", "Covering-space sizes (tetrahedra per object): " +
            "; ".join(f"{r['name']}: {r['sizes']}" for r in rows), "",
            "Under-approximation loss (share of brute-force covering tetrahedra missed, 4 objects × 120 sampled "
            "in-range tetrahedra; brute force = centroid and 4 near-corner points see the object by the exact "
            "view-cone test): " + "; ".join(f"{r['name']}: {100 * r['lost']:.1f} % (sound: {r['sound']})"
                                            for r in rows if "lost" in r), "",
            "## Graph SOM (beside A5 Table III) and the exact covering tour", "",
            "| scene | SOM s/epoch | SOM s for 20/40/60 epochs (A5 min) | length after 20/40/60 (A5 after 40/60) | best | "
            "verified | k | exact (highs-cover) status / length / gap / s | SOM on the k-sampled groups | "
            "cover-local on them | peak MB (A5 ≈1 GB / 10 GB) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        a = TABLE3.get(r["name"])
        times = "/".join(f"{r['som_epoch_s'] * e:.1f}" for e in (20, 40, 60))
        if a:
            times += f" ({'/'.join(f'{x:g}' for x in a[1])} min)"
        lens = "/".join(fmt(r["som_lengths"][e], ".2f") for e in (20, 40, 60))
        if a:
            lens += f" ({a[2][0]}/{a[2][1]})"
        st, obj, bound, gap, ok = r["exact"]
        gap_s = fmt(None if gap is None else 100 * gap, ".2f") + " %"
        out.append(f"| {r['name']} | {r['som_epoch_s']:.3f} | {times} | {lens} | {r['som_best']:.2f} | "
                   f"{r['som_verified']} | {r['samples']} | {st} / {fmt(obj, '.2f')} / {gap_s} / {r['exact_s']:.1f} | "
                   f"{fmt(r['som_sampled'], '.2f')} | {fmt(r['local_sampled'], '.2f')} | {r['peak_mb']:.0f} |")
    t = target
    out += ["", f"Exact target (issue 17: ≤ 20 objects, 5k-node roadmap, ≤ 120 s): {t['objects']} objects, "
            f"{t['nodes']} roadmap nodes, k = {t['k']} nodes per covering space: highs-cover {t['status']}, "
            f"length {fmt(t['objective'], '.2f')}, bound {fmt(t['bound'], '.2f')}, gap "
            f"{fmt(None if t['gap'] is None else 100 * t['gap'], '.2f')} %, {t['seconds']:.1f} s (time limit 120 s), "
            f"verified {t['verified']}; graph SOM on the same groups {fmt(t['som'], '.2f')}.  "
            f"HiGHS: {t['message'][:160]}"]
    out += ["", "Notes: the SOM rows use the full covering spaces (A5's setting); the exact tour and the two "
            "heuristics beside it use the covering spaces sampled to k nodes each (farthest-point sampling), "
            "so the exact optimum is the optimum of that sampled problem, and the full-space SOM may be shorter "
            "than it; larger k does not finish: on Scene 1, k = 25 stopped at the 150 s limit with a 22 % gap and the full covering spaces (734 nodes) with a 61 % gap (run by hand, 2 cores, load ≈ 7).  After convergence of the SOM the later epochs' length is the converged one.  Path lengths are not comparable with A5's 27.3/26.3 (different scenes and ρ); the "
            "trend over epochs is.  No row asserts a speed."]
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    main()
