"""Copy the latest tables of benchmarks/results/*.md into README.md between the BENCHMARKS markers."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TITLES = {
    "disjoint_paths": "Uniform landmark selection (`bench_disjoint_paths.py`)",
    "landmark_selection": "Weighted landmark selection (`bench_landmark_selection.py`)",
    "tsp": "TSP: exact branch-and-cut and heuristics on TSPLIB (`bench_tsp.py`)",
    "som": "Self-organising maps (`bench_som.py`)",
    "placement": "Landmark placement (`bench_placement.py`)",
    "compare": "Comparison harness (`bench_compare.py`)",
    "tspn": "TSP with neighbourhoods (`bench_tspn.py`)",
    "gtsp": "Generalised TSP on GTSPLIB (`bench_gtsp.py`)",
    "watchman": "Watchman routes, d-WRP (`bench_watchman.py`)",
    "exploration": "Exploration (`bench_exploration.py`)",
}


def main() -> None:
    parts = []
    for name, title in TITLES.items():
        path = ROOT / "benchmarks" / "results" / f"{name}.md"
        if path.exists():
            parts.append(f"### {title}\n\n<details><summary>table (benchmarks/results/{name}.md)</summary>\n\n"
                         f"{path.read_text().strip()}\n\n</details>\n")
    readme = ROOT / "README.md"
    text = readme.read_text()
    start, end = "<!-- BENCHMARKS:START -->", "<!-- BENCHMARKS:END -->"
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(head + start + "\n" + "\n".join(parts) + end + tail)
    print(f"README: {len(parts)} benchmark tables")


if __name__ == "__main__":
    main()
