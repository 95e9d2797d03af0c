"""Builds notebooks/10_inspection3d.ipynb (run from the repository root, then execute it with
``python notebooks/src/execute.py notebooks/10_inspection3d.ipynb``; ``NAVOPT_QUICK=1`` shrinks it)."""

import nbformat as nbf

cells = []
md = lambda s: cells.append(nbf.v4.new_markdown_cell(s))  # noqa: E731
code = lambda s: cells.append(nbf.v4.new_code_cell(s))  # noqa: E731

md(r"""# 10 — 3D multi-goal inspection planning with covering spaces (thesis A5)

An aerial robot with an omnidirectional camera of range ρ must see every **object triangle** of a 3D
city along a shortest closed path.  The pipeline of A5: (1) a tetrahedral mesh of the free space,
(2) a PRM on the tetrahedron centroids, (3) the **covering space** of each object (the tetrahedra
from which all of it is seen within ρ — an under-approximation that guarantees coverage), (4) a
closed path that enters every covering space: A5's **graph SOM**, and here also the **exact covering
tour** (branch-and-cut on HiGHS, `solvers.forms.CoveringTourProblem`).  Every path is checked by
`Inspection3D.verify()` with exact occlusion tests (view cones against all triangles), not with the
covering tables.  Our scenes are seeded `city_scene`s (A5's are not published), so all numbers are
analogues.  `NAVOPT_QUICK=1` shrinks sizes.""")

code(r"""import os, time, tempfile
import numpy as np
import matplotlib.pyplot as plt
from formulations.inspection3d import (Inspection3D, city_scene, voxel_mesh, tetgen_available, tetgen_mesh,
                                       covering_space, plot_scene, scene_from_mesh_file, scene_to_mesh_file)
from formulations.inspection3d.occlusion import segments_hit_mesh, sees_object
QUICK = os.environ.get("NAVOPT_QUICK", "0") not in ("", "0")
SIZE, BUILDINGS, OBJECTS, VOXEL = ((10, 10, 3), 4, 5, 0.5) if QUICK else ((16, 16, 4), 8, 8, 0.5)
RHO = 3.0""")

md(r"""## 1. A city-like scene

Box buildings on a ground plane, every face split into unit squares of two triangles (normals into
the free space); the objects are random wall and roof triangles.  The scene survives a round trip
through a Wavefront OBJ file (objects in the group `object`).""")

code(r"""scene = city_scene(size=SIZE, n_buildings=BUILDINGS, n_objects=OBJECTS, seed=7)
path = scene_to_mesh_file(scene, os.path.join(tempfile.mkdtemp(), "city.obj"))
again = scene_from_mesh_file(path)
assert again.objects == scene.objects and np.array_equal(again.triangles, scene.triangles)
print(f"{scene.n_triangles} triangles, {len(scene.objects)} objects, workspace {scene.bounds.tolist()} m")
ax = plot_scene(scene, title="city scene with the object triangles (orange)")
plt.show()""")

md(r"""## 2. Tetrahedral mesh of the free space

The default mesh needs nothing beyond numpy/scipy: free voxels split into the six Kuhn
tetrahedra (well shaped, centroid inside, and conforming to the scene's unit-square faces).
TetGen (`tetgen`, an optional AGPL extra) gives a quality Delaunay mesh of the same free space.""")

code(r"""t0 = time.perf_counter(); mesh = voxel_mesh(scene, VOXEL); t_mesh = time.perf_counter() - t0
box = np.prod(scene.bounds[1] - scene.bounds[0])
print(f"Kuhn voxel mesh: {mesh.n_tets} tetrahedra in {1e3 * t_mesh:.0f} ms, free volume {mesh.volumes.sum():.1f} "
      f"of {box:.0f} m³, min quality {mesh.quality().min():.2f}")
if tetgen_available():
    t0 = time.perf_counter(); tg = tetgen_mesh(scene, max_volume=0.2); t_tg = time.perf_counter() - t0
    print(f"TetGen mesh: {tg.n_tets} tetrahedra in {1e3 * t_tg:.0f} ms, free volume {tg.volumes.sum():.1f} m³, "
          f"min quality {tg.quality().min():.3f}")
else:
    print("tetgen is not installed: the TetGen path is skipped")""")

md(r"""## 3. Covering spaces and their independent check

A5 Algorithms 1–3: the dependency faces of each tetrahedron (faces whose plane has a vertex of the
object beyond it), closure propagated backwards from faces that hit an obstacle.  The check here is
independent: segments from random interior points of covering tetrahedra to the object's vertices
and interior points must cross no other triangle, and a brute-force covering set (interior points
that see the object by the exact view-cone test) shows how much the under-approximation loses.""")

code(r"""p = Inspection3D(scene, RHO, voxel_size=VOXEL)
t0 = time.perf_counter(); cs = p.covering; t_cov = time.perf_counter() - t0
print(f"{len(cs.sizes)} covering spaces in {1e3 * t_cov:.0f} ms, sizes {cs.sizes}")
rng = np.random.default_rng(0)
tri = scene.triangle_points
for i, (tid, obj) in enumerate(zip(scene.objects, scene.object_points)):
    pick = rng.choice(cs.members[i], min(60, len(cs.members[i])), replace=False)
    pts = np.einsum("kj,kjd->kd", rng.dirichlet(np.ones(4), len(pick)), mesh.corners[pick])
    targets = np.vstack([obj, rng.dirichlet(np.ones(3), 5) @ obj])
    a, b = np.repeat(pts, len(targets), 0), np.tile(targets, (len(pts), 1))
    keep = np.ones(len(tri), bool); keep[tid] = False
    blocked = segments_hit_mesh(a, b - 1e-6 * (b - a), tri[keep]).sum()
    in_range = np.flatnonzero(np.linalg.norm(mesh.corners[:, :, None] - obj[None, None], axis=3).max((1, 2)) <= RHO)
    test = rng.choice(in_range, min(80, len(in_range)), replace=False)
    samples = 0.9 * mesh.corners + 0.1 * mesh.centroids[:, None]
    brute = [e for e in test if all(sees_object(x, obj, tri, RHO, exclude=[tid]) for x in [mesh.centroids[e], *samples[e]])]
    loose = covering_space(mesh, obj, RHO, connected=False)
    print(f"object {i}: {len(a)} rays from covering tetrahedra, {blocked} blocked; brute force on {len(test)} "
          f"in-range tetrahedra finds {len(brute)} covering, ours misses {100 * (1 - np.isin(brute, loose).mean()):.1f} %")
    assert blocked == 0""")

code(r"""show = [0, 1]
ax = plot_scene(scene, covering_points={i: mesh.centroids[cs.members[i]] for i in show},
                title=f"covering spaces of objects {show} (ρ = {RHO} m)")
plt.show()""")

md(r"""## 4. Roadmap and inspection paths

The PRM joins face neighbours and the nearest centroids; edges that cross the mesh are rejected and
unconnected centroids dropped.  The graph SOM runs on the full covering spaces; the exact covering
tour on the covering spaces sampled to `k` nodes each (the same sampled problem is then also given to
the SOM and to the local search, so the gap to the proven optimum is on the same problem).""")

code(r"""r = p.roadmap
print(f"roadmap: {r.n_nodes} nodes, {r.n_edges} edges, {r.rejected_edges} edges rejected, {len(r.dropped)} centroids dropped")
t0 = time.perf_counter(); som = p.solve("graph-som", seed=0, epochs=60); t_som = time.perf_counter() - t0
print(som, f"{t_som:.1f} s, {np.mean(som.metrics['epoch_seconds']):.3f} s per epoch, after 20/40/60 epochs:",
      {e: round(v, 2) for e, v in som.metrics["recorded"].items()})
k = 6 if QUICK else 10
q = Inspection3D(scene, RHO, voxel_size=VOXEL, covering_samples=k)
runs = {}
for m in ("highs-cover", "cover-local", "graph-som"):
    t0 = time.perf_counter(); runs[m] = q.solve(m, seed=0, time_limit=120); dt = time.perf_counter() - t0
    print(f"{m:12s} on the {k}-sampled covering spaces: {runs[m].status.name:8s} L = {runs[m].objective:7.3f} m "
          f"verified {runs[m].verdict.feasible}  {dt:5.1f} s")
opt = runs["highs-cover"]
assert opt.status.name == "OPTIMAL" and all(x.objective >= opt.objective - 1e-6 for x in runs.values())""")

code(r"""fig = plt.figure(figsize=(14, 6))
for j, (name, res) in enumerate([("graph SOM, full covering spaces", som), (f"exact covering tour, k = {k}", opt)]):
    ax = fig.add_subplot(1, 2, j + 1, projection="3d")
    res.solution.plot(ax=ax)
    ax.set_title(f"{name}: L = {res.objective:.2f} m\n{int(res.solution.seen.sum())}/{len(scene.objects)} objects seen "
                 "(exact occlusion test)", fontsize=9)
plt.show()
plt.figure(figsize=(6, 3))
plt.plot(np.arange(1, len(som.metrics["lengths_by_epoch"]) + 1), som.metrics["lengths_by_epoch"], label="graph SOM tour")
plt.axhline(opt.objective, color="k", ls="--", label=f"exact optimum on the {k}-sampled spaces")
plt.xlabel("epoch"); plt.ylabel("tour length [m]"); plt.title("graph SOM: tour length per epoch"); plt.legend()
plt.show()""")

md(r"""## 5. A5's scale

`benchmarks/bench_inspection3d.py` builds meshes of about 2.5k, 11k, 27k and 113k tetrahedra and
puts construction times, SOM epochs and lengths, the exact tour and peak memory beside A5's Tables
II and III (`benchmarks/results/inspection3d.md`).""")

code(r"""from pathlib import Path
res = Path("..") / "benchmarks" / "results" / "inspection3d.md"
print(res.read_text() if res.exists() else "run benchmarks/bench_inspection3d.py first")""")

nb = nbf.v4.new_notebook()
nb.cells = cells
nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
nbf.write(nb, "notebooks/10_inspection3d.ipynb")
print("wrote notebooks/10_inspection3d.ipynb")
