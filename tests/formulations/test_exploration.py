"""The exploration simulator (A9/A10): sensing, frontiers, strategies, runs on real maps, bad input."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from formulations.exploration import (RangeSensor, explore, frontier_cells, frontier_components,
                                      frontier_representatives, open_path_length, open_path_order,
                                      representative_count)
from formulations.exploration.grid import free_space_graph, geodesic_distances
from instances.grid_maps import GridMap, office_map, read_moving_ai_map, read_ros_map
from tests.conftest import QUICK


def _free_start(g: GridMap, k: int = 0):
    return tuple(int(v) for v in np.argwhere(g.free)[k])


def test_sensor_sees_walls_not_behind_them():
    occ = np.zeros((9, 9), dtype=bool)
    occ[:, 5] = True
    seen = RangeSensor(4.0).observe(occ, (4, 2))
    assert seen[4, 5] and not seen[4, 6:].any()
    assert seen[4, 2] and seen[0, 2] and not seen[8, 0]     # (0, 2) is 4 away; (8, 0) is sqrt(20) away
    d2 = (np.argwhere(seen) - [4, 2]) ** 2
    assert (d2.sum(axis=1) <= 16).all()


def test_frontiers_and_representative_rules():
    unknown = np.zeros((6, 12), dtype=bool)
    unknown[:, 8:] = True
    fr = frontier_cells(~unknown, unknown)
    assert np.flatnonzero(fr.any(axis=0)).tolist() == [7]
    comps = frontier_components(fr)
    assert len(comps) == 1 and len(comps[0]) == 6
    # A9: 1 + f/(2D); A10: 1 + floor(f/(1.8 D) + 0.5)
    assert representative_count(100, 5, "a9") == 11 and representative_count(100, 5, "a10") == 12
    with pytest.raises(ValueError, match="rule"):
        representative_count(10, 3, "a11")
    reps = frontier_representatives(comps, 1.0, "a9", seed=3)
    assert len(reps) == 4 and all(fr[r, c] for r, c in reps)
    assert np.array_equal(reps, frontier_representatives(comps, 1.0, "a9", seed=3))


@settings(max_examples=20, deadline=None)
@given(st.integers(2, 7), st.integers(0, 10_000))
def test_open_path_order_is_optimal_on_small_instances(n, seed):
    rng = np.random.default_rng(seed)
    P = rng.random((n + 1, 2)) * 50
    D = np.linalg.norm(P[:, None] - P[None], axis=2)
    s, g = D[0, 1:], D[1:, 1:]
    best = min(open_path_length(s, g, p) for p in itertools.permutations(range(n)))
    assert open_path_length(s, g, open_path_order(s, g)) == pytest.approx(best)
    lkh = open_path_order(s, g, tour_method="lkh", seed=1)      # the virtual-vertex trick
    assert sorted(lkh) == list(range(n))
    assert open_path_length(s, g, lkh) == pytest.approx(best, rel=1e-3)


@pytest.mark.parametrize("strategy", ["greedy", "tsp-cost"])
def test_single_robot_explores_a_real_map(shared_instances, strategy):
    g = read_moving_ai_map(shared_instances / "grid_maps" / "room-32-32-4.map")
    run = explore(g, [_free_start(g)], strategy, sensor_range=6, replanning_period=5, seed=2)
    assert run.complete and run.coverage[-1] == 1.0
    assert np.all(np.diff(run.coverage) >= 0)
    tr = run.trajectories[0]
    step = np.abs(np.diff(tr, axis=0))
    assert step.max() <= 1 and np.all(g.free[tr[:, 0], tr[:, 1]])      # moves on free cells, one cell at a time
    assert run.distances[0] == pytest.approx(np.where(step.sum(axis=1) == 2, np.sqrt(2), 1.0).sum())
    again = explore(g, [_free_start(g)], strategy, sensor_range=6, replanning_period=5, seed=2)
    assert again.steps == run.steps and np.array_equal(again.distances, run.distances)


@pytest.mark.parametrize("strategy", ["greedy", "iterative", "hungarian", "mtsp"])
def test_team_strategies_explore_an_office(strategy):
    g = office_map(3, 2, room_size=8, seed=4)
    starts = [_free_start(g, k) for k in (0, 5, 10)]
    run = explore(g, starts, strategy, sensor_range=6, replanning_period=7, seed=1, record_snapshots=True)
    assert run.complete and run.coverage[-1] == 1.0
    assert len(run.distances) == 3 and run.max_distance > 0
    assert run.snapshots and run.snapshots[0].robot_goal.shape[0] == 3


def test_ros_occupancy_grid_exploration(shared_instances):
    g = read_ros_map(shared_instances / "occupancy_grid" / "turtlebot3_world" / "map.yaml").cropped()
    h, w = (s // 4 * 4 for s in g.shape)
    blocks = g.occupied[:h, :w].reshape(h // 4, 4, w // 4, 4).any(axis=(1, 3))   # 0.2 m cells
    coarse = GridMap(blocks, g.resolution * 4)
    free = np.argwhere(coarse.free)
    start = tuple(free[len(free) // 2])
    run = explore(coarse, [start], "tsp-cost", sensor_range=1.0 / coarse.resolution, replanning_period=3, seed=0)
    assert run.complete and run.coverage[-1] == 1.0


def test_disconnected_free_space_is_reported():
    occ = np.ones((10, 21), dtype=bool)
    occ[1:9, 1:10] = False
    occ[1:9, 11:20] = False      # a second room with no door
    run = explore(GridMap(occ), [(4, 4)], "greedy", sensor_range=3)
    assert run.complete and run.coverage[-1] == 1.0
    assert "72 free cells are not reachable" in run.message
    assert not run.known[4, 15]


def test_bad_input():
    g = office_map(2, 1, room_size=6, seed=1)
    ok = _free_start(g)
    with pytest.raises(ValueError, match="zero robots"):
        explore(g, [], "greedy")
    with pytest.raises(ValueError, match=r"starts\[0\] = \(0, 0\) is in an obstacle"):
        explore(g, [(0, 0)], "greedy")
    with pytest.raises(ValueError, match="outside"):
        explore(g, [(100, 0)], "greedy")
    for rho in (0, -2, float("nan")):
        with pytest.raises(ValueError, match="sensor_range"):
            explore(g, [ok], "greedy", sensor_range=rho)
    with pytest.raises(ValueError, match="strategy"):
        explore(g, [ok], "nearest")
    with pytest.raises(ValueError, match="one robot"):
        explore(g, [ok, _free_start(g, 3)], "tsp-cost")
    with pytest.raises(ValueError, match="replanning_period"):
        explore(g, [ok], "greedy", replanning_period=0)
    with pytest.raises(TypeError, match="GridMap"):
        explore(np.zeros((3, 3)), [ok], "greedy")
    unk = np.zeros(g.shape, dtype=bool)
    unk[ok] = True
    g2 = GridMap(g.occupied, g.resolution, unknown=unk)
    with pytest.raises(ValueError, match="unknown space"):
        explore(g2, [ok], "greedy")


def test_max_steps_stops_with_a_message():
    g = office_map(3, 2, room_size=8, seed=4)
    run = explore(g, [_free_start(g)], "greedy", sensor_range=4, max_steps=5)
    assert not run.complete and run.steps == 5 and "max_steps" in run.message


def test_geodesics_forbid_corner_cutting():
    free = np.array([[1, 0], [0, 1]], dtype=bool)
    d = geodesic_distances(free_space_graph(free), [0])
    assert np.isinf(d[0, 3])


def test_paired_a9_sweep_and_tables():
    from formulations.exploration import experiments as X

    g = office_map(2, 1, room_size=6, seed=1)
    starts = X.perturbed_starts(g, (9, 2), 3, seed=4)
    assert len(set(starts)) == 3 and all(g.free[s] for s in starts)
    df = X.a9_sweep({"office": g}, ranges_m=(2.0,), runs=2)
    assert len(df) == 4 and set(df.strategy) == {"greedy", "tsp-cost"} and df.complete.all()
    table = X.a9_table(df)
    assert table.count("\n") == 2 and "| 2 | 2 |" in table and "84.4–88.7" in table
    df10 = X.a10_sweep(g, team_sizes=(2,), runs=2, record_snapshots=True)
    assert len(df10) == 8 and df10.complete.all()
    assert "| 2 | 3 | 2 |" in X.a10_table(df10.assign(rho_m=3.0))


def test_cells_per_step_moves_faster():
    g = office_map(3, 1, room_size=8, seed=2)
    one = explore(g, [_free_start(g)], "greedy", sensor_range=4, cells_per_step=1)
    three = explore(g, [_free_start(g)], "greedy", sensor_range=4, cells_per_step=3)
    assert one.complete and three.complete
    assert three.steps < 0.8 * one.steps      # goals are often nearer than 3 cells, so not 1/3
    assert max(np.abs(np.diff(three.trajectories[0], axis=0)).max(), 0) <= 1   # still one cell per move


# ---------------------------------------------------------------- the mission as a model
def test_mission_verify_recomputes_the_simulators_distance():
    from formulations.exploration import ExplorationMission, two_rooms_grid

    g = two_rooms_grid()
    p = ExplorationMission(g, ((2, 2), (9, 2)), sensor_range=3.0, replanning_period=3)
    for strategy in p.methods():
        r = p.solve(strategy, seed=2)
        assert r.verdict.feasible, (strategy, r.verdict.violations)
        run = r.solution
        assert r.objective == pytest.approx(run.max_distance * g.resolution)
        assert r.metrics["steps"] == run.steps


def test_mission_verify_rejects_a_teleporting_trajectory():
    import dataclasses

    from formulations.exploration import ExplorationMission, two_rooms_grid

    p = ExplorationMission(two_rooms_grid(), ((2, 2),), sensor_range=3.0)
    run = p.solve("greedy", seed=0).solution
    t = np.array(run.trajectories[0])
    t[len(t) // 2] = (2, 15)  # a jump across the map
    bad = dataclasses.replace(run, trajectories=[t])
    v = p.verify(bad)
    assert not v.feasible and any("jumps" in s for s in v.violations)


def test_mission_rejects_bad_input():
    from formulations.exploration import ExplorationMission, two_rooms_grid

    g = two_rooms_grid()
    with pytest.raises(ValueError, match="starts\\[0\\]"):
        ExplorationMission(g, ((0, 0),))
    with pytest.raises(ValueError, match="sensor_range"):
        ExplorationMission(g, ((2, 2),), sensor_range=0.5)
    with pytest.raises(TypeError, match="starts"):
        ExplorationMission(g, ((2.5, 2),))


def test_a9_sweep_through_compare_matches_direct_runs(tmp_path):
    from formulations.exploration import explore, two_rooms_grid
    from formulations.exploration.experiments import a9_sweep

    g = two_rooms_grid()
    df = a9_sweep({"office": g}, ranges_m=(1.5,), runs=2, store=tmp_path / "a9.sqlite")
    assert len(df) == 4 and set(df.strategy) == {"greedy", "tsp-cost"}
    for row in df.to_dict("records"):
        start = None  # recompute the run directly from the same mission and seed
        from formulations.exploration.experiments import perturbed_starts

        free = np.argwhere(g.free)
        base = tuple(free[np.random.default_rng(0).choice(len(free), size=1, replace=False)[0]])
        start = perturbed_starts(g, base, 1, 0 + 1000 * (row["pose"] - 1) + row["run"])
        run = explore(g, start, row["strategy"], sensor_range=1.5 / g.resolution, replanning_period=2,
                      representatives="a9", seed=row["run"])
        assert row["L_m"] == pytest.approx(run.max_distance * g.resolution)
        assert row["steps"] == run.steps
    again = a9_sweep({"office": g}, ranges_m=(1.5,), runs=2, store=tmp_path / "a9.sqlite")  # resumed: same rows
    assert sorted(again.L_m) == sorted(df.L_m)


def test_field_of_view_is_a_subset_centred_on_the_heading():
    """fov = 360 ignores the heading; a narrower field sees a subset of the full disc, only cells within
    ±fov/2 of the heading (plus the 8 neighbours), and writing into ``out`` equals or-ing the masks."""
    rng = np.random.default_rng(5)
    occ = rng.random((25, 25)) < 0.12
    occ[12, 12] = False
    full = RangeSensor(7.0).observe(occ, (12, 12))
    for heading in [(0, 1), (1, 1), (-1, 0), (1, -1)]:
        assert np.array_equal(RangeSensor(7.0, fov=360).observe(occ, (12, 12), heading), full)
        for fov in (90.0, 180.0, 270.0):
            part = RangeSensor(7.0, fov=fov).observe(occ, (12, 12), heading)
            assert not (part & ~full).any()
            d = np.argwhere(part) - [12, 12]
            far = (d ** 2).sum(axis=1) > 2
            ang = np.degrees(np.arctan2(d[far, 0], d[far, 1]) - np.arctan2(*heading))
            assert (np.abs((ang + 180) % 360 - 180) <= fov / 2 + 1e-6).all()
            assert part[11:14, 11:14].sum() == (~occ[11:14, 11:14]).sum() + occ[11:14, 11:14].sum()
        known = rng.random((25, 25)) < 0.3
        expect = known | RangeSensor(7.0, fov=180).observe(occ, (12, 12), heading)
        RangeSensor(7.0, fov=180).observe(occ, (12, 12), heading, out=known)
        assert np.array_equal(known, expect)
    with pytest.raises(ValueError, match="fov"):
        RangeSensor(3.0, fov=0)


def test_first_hit_sees_walls_at_grazing_angles():
    """A wall along a row, seen from two cells away: without first_hit the wall cells at grazing angles
    stay unknown; with it every wall cell well within range is seen, and only obstacle cells are added."""
    occ = np.zeros((7, 31), dtype=bool)
    occ[4, :] = True
    plain = RangeSensor(10.0).observe(occ, (2, 15))
    hit = RangeSensor(10.0, first_hit=True).observe(occ, (2, 15))
    assert not (plain & ~hit).any()
    assert occ[hit & ~plain].all() and (hit & ~plain).any()
    # (the wall cells within 8 of the 10 cells: at the very edge of the range, the rounded line to a wall
    # cell may run into its neighbour first)
    in_range = [c for c in range(31) if (4 - 2) ** 2 + (c - 15) ** 2 <= 64]
    assert hit[4, in_range].all() and not plain[4, in_range].all()
    assert not hit[5:].any()                                 # nothing behind the wall


@pytest.mark.parametrize("fov", [180.0, 270.0])
def test_narrow_field_of_view_explores_completely(fov):
    g = office_map(rooms_x=2, rooms_y=1, room_size=6, seed=1)
    for strategy in ("greedy", "tsp-cost"):
        run = explore(g, [(9, 2)], strategy, sensor_range=4, fov=fov, first_hit=True, replanning_period=2, seed=0)
        assert run.complete and run.coverage[-1] == 1.0
        omni = explore(g, [(9, 2)], strategy, sensor_range=4, first_hit=True, replanning_period=2, seed=0)
        assert omni.complete


def test_every_mission_method_honours_the_time_limit():
    """On a map too big to explore in 0.5 s every method returns within limit·1.1 + 1 s, FEASIBLE (the
    partial mission verifies), termination 'time_limit', and the message says the limit stopped it."""
    import time

    from formulations.exploration import ExplorationMission, two_rooms_grid
    from solvers import Status, solve

    g = two_rooms_grid(60, 90)
    for starts in (((2, 2),), ((2, 2), (57, 2))):
        p = ExplorationMission(g, starts, sensor_range=3.0)
        for method in sorted(p.methods()):
            t0 = time.perf_counter()
            r = solve(p, method, time_limit=0.5, seed=0)
            assert time.perf_counter() - t0 <= 0.5 * 1.1 + 1
            assert r.status is Status.FEASIBLE and r.termination == "time_limit"
            assert "time limit" in r.message and r.objective > 0
            assert not r.solution.complete and r.solution.time_limited


def test_stage_campaign_resumes_and_pairs_the_starts(shared_instances, tmp_path):
    """Two A9 jobs on cave (coarse cells): rows are verified FEASIBLE runs, both methods of a run start
    from the same cell, and a second call runs nothing (resumed from the CSV)."""
    from formulations.exploration.campaign import a9_jobs, protocol_jobs, read_campaign, run_campaign

    folder = shared_instances / "stage_maps"
    if not (folder / "cave.png").exists():
        pytest.skip(f"the Stage bitmap cave.png is absent from {folder}")
    jobs = [j for j in a9_jobs(maps=("cave",), ranges_m=(5.0,), runs=1, resolution=0.5) if j["pose"] == 1]
    csv = tmp_path / "c.csv"
    assert run_campaign(jobs, csv, folder) == 2
    assert run_campaign(jobs, csv, folder) == 0
    df = read_campaign(csv)
    assert (df.status == "FEASIBLE").all() and df.start_cells.nunique() == 1
    assert set(df.strategy) == {"greedy", "tsp-cost"} and (df.L_m > 0).all()
    # the protocol's order: every configuration's run k before any run k + 1
    order = [(j["study"], j["run"]) for j in protocol_jobs(3, 2)]
    assert [k for _, k in order] == sorted(k for _, k in order)
    assert sum(s == "a9" for s, _ in order) == 3 * 60 and sum(s == "a10" for s, _ in order) == 2 * 48


def test_stage_tables_word_the_verdicts_by_the_rule():
    """Synthetic rows: TSP 20 % shorter in 30 pairs is an analogue whose ratio CI holds 80 %; with 5
    pairs the row says 'not reproduced: 5 runs of 30'; equal methods are not called shorter; the
    Wilcoxon marks follow the sign of the difference."""
    import pandas as pd

    from formulations.exploration.campaign import a9_rows, a10_rows

    rng = np.random.default_rng(0)
    rows = []
    for k in range(30):
        g = 200 + rng.normal(0, 5)
        for strategy, L in (("greedy", g), ("tsp-cost", 0.8 * g + rng.normal(0, 1))):
            rows.append(dict(study="a9", map="cave", pose=1, rho_m=2.0, run=k, strategy=strategy, L_m=L, status="FEASIBLE"))
        for strategy, L in (("greedy", g), ("tsp-cost", g)):
            rows.append(dict(study="a9", map="cave", pose=2, rho_m=2.0, run=k, strategy=strategy, L_m=L, status="FEASIBLE"))
            if k < 5:
                rows.append(dict(study="a9", map="autolab", pose=1, rho_m=2.0, run=k, strategy=strategy,
                                 L_m=L * (0.85 if strategy == "tsp-cost" else 1), status="FEASIBLE"))
    out = {(r["map"], r["pose"], r["rho_m"]): r for r in a9_rows(pd.DataFrame(rows))}
    r = out[("cave", 1, 2.0)]
    assert r["runs"] == 30 and r["shorter"] and r["ratio"][1] < 80 < r["ratio"][2]
    assert r["verdict"].startswith("analogue: TSP shorter, ratio differs")      # thesis 82.34 % is outside
    assert not out[("cave", 2, 2.0)]["shorter"] and "not significantly shorter" in out[("cave", 2, 2.0)]["verdict"]
    assert out[("autolab", 1, 2.0)]["verdict"].startswith("not reproduced: 5 runs of 30")
    assert out[("cave", 1, 5.0)]["verdict"] == "not reproduced: 0 runs of 30"
    team = []
    for k in range(20):
        base = 100 + rng.normal(0, 3)
        for strategy, f in (("greedy", 1.3), ("iterative", 1.0), ("hungarian", 1.0), ("mtsp", 0.9)):
            team.append(dict(study="a10", rho_m=3.0, robots=5, smax=7, run=k, strategy=strategy, L_m=base * f,
                             status="FEASIBLE"))
    (rec,) = [r for r in a10_rows(pd.DataFrame(team)) if r["runs"]]
    assert [s for s, _ in rec["signs"]] == ["+", "=", "+"] and rec["best"] == "mtsp"


def test_default_sensor_keeps_the_earlier_runs_per_seed():
    """The field of view, first-hit beams and in-place sensing are off or equivalent by default: these
    runs equal those of the simulator before they were added (steps and distances recorded then)."""
    g = office_map(2, 2, room_size=8, seed=1, resolution=0.5)
    recorded = {("greedy", 1): (149, [156.870058]), ("tsp-cost", 1): (144, [152.698485]),
                ("mtsp", 2): (70, [70.828427, 74.556349]), ("hungarian", 2): (85, [90.384776, 92.455844])}
    for (strategy, m), (steps, dist) in recorded.items():
        run = explore(g, [(9, 2), (9, 4)][:m], strategy, sensor_range=5, replanning_period=2, seed=3)
        assert run.steps == steps and np.allclose(run.distances, dist, atol=1e-6)


def test_smax_study_rows_and_claims_follow_the_measurements():
    """Synthetic s_max rows: L growing with s_max and MTSP 10 % below the others make both claims hold;
    a Hungarian as short as MTSP at one s_max breaks claim 2 and the table says where."""
    import pandas as pd

    from formulations.exploration.smax_study import a10_smax_claims, a10_smax_jobs, a10_smax_rows, a10_smax_table

    jobs = a10_smax_jobs((1, 3, 7), runs=2)
    for bad, field in (({"smax_values": (1, 2.5)}, "smax_values"), ({"smax_values": ()}, "smax_values"),
                       ({"runs": 0}, "runs")):
        with pytest.raises(ValueError, match=field):
            a10_smax_jobs(**bad)
    assert [(j["run"], j["smax"]) for j in jobs][:5] == [(0, 1)] * 4 + [(0, 3)]
    rng = np.random.default_rng(1)
    rows = []
    for smax in (1, 3, 7, 10):
        for k in range(20):
            base = 50 + 2 * smax + rng.normal(0, 1)
            for strategy, f in (("greedy", 1.3), ("iterative", 1.05), ("hungarian", 1.0 if smax != 10 else 0.85),
                                ("mtsp", 0.9)):
                rows.append(dict(study="a10", rho_m=3.0, robots=7, smax=smax, run=k, strategy=strategy,
                                 L_m=base * f, decision_s=0.1, status="FEASIBLE"))
    df = pd.DataFrame(rows)
    recs = {r["smax"]: r for r in a10_smax_rows(df)}
    assert recs[1]["best"] == "mtsp" and recs[1]["mtsp_vs_hungarian"][0] == "+"
    assert recs[10]["best"] == "hungarian" and recs[10]["mtsp_vs_hungarian"][0] == "-"
    claims = a10_smax_claims(df)
    # Hungarian's L falls at s_max = 10: the trend holds for the other three only
    assert "— holds for greedy, iterative, mtsp (3 of 4" in claims
    assert "at 3 of 4 values" in claims and "does not hold on the means (best elsewhere: hungarian at 10)" in claims
    assert "| 10 | 2.50 | 20 |" in a10_smax_table(df)
    three = a10_smax_claims(df[df.smax < 10])
    assert "— holds (4 of 4" in three and "— holds on the means." in three
