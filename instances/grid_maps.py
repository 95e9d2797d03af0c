"""Grid maps for exploration: Moving AI ``.map`` files, ROS ``map_server`` occupancy grids
(``.pgm`` + ``.yaml``), polygon maps rasterised at a resolution, and seeded office-like generators.

Every reader returns a :class:`GridMap`: a boolean obstacle array (row 0 is the top row of the
file or image), the cell size in metres and the world origin of the bottom-left cell.  Malformed
files raise :class:`instances.ParseError` naming the file and the line.

References
----------
Sturtevant, N. "Benchmarks for grid-based pathfinding", IEEE T-CIAIG 4(2), 2012 (the ``.map``
format).  ROS ``map_server`` documentation (the ``.yaml`` keys and the ``trinary`` interpretation).
Faigl, thesis, A9 §III and A10 §IV (digest §10–§11): occupancy grids of the explored buildings.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import ParseError, read_text

__all__ = ["GridMap", "read_moving_ai_map", "read_ros_map", "read_grid_map", "rasterize_free_space",
           "office_map", "parse_moving_ai_map_text"]

#: characters of the Moving AI format that a ground robot can pass
_PASSABLE = set(".GS")
_BLOCKED = set("@OTW")


@dataclass(frozen=True, eq=False)
class GridMap:
    """An occupancy grid of a known world (the ground truth an exploration run discovers).

    Parameters
    ----------
    occupied : ndarray of bool, shape (height, width)
        True for obstacle cells (and cells outside the world).
    resolution : float
        Cell side in metres.
    origin : tuple of float
        World coordinates (x, y) of the corner of the bottom-left cell (ROS convention).
    name : str
        Label for tables and plots.
    unknown : ndarray of bool, optional
        Cells the source map marks as unknown (outside the mapped world; they are also obstacles).

    Examples
    --------
    >>> g = GridMap(np.array([[False, True], [False, False]]), resolution=0.5)
    >>> g.shape, g.free_cells, g.size_m
    ((2, 2), 3, (1.0, 1.0))
    """
    occupied: np.ndarray
    resolution: float = 1.0
    origin: tuple = (0.0, 0.0)
    name: str = ""
    unknown: np.ndarray | None = None
    free: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupied)
        if occ.ndim != 2 or min(occ.shape) < 1:
            raise ValueError(f"occupied must be a non-empty 2-D array, got shape {occ.shape}")
        occ = occ.astype(bool).copy()
        occ.setflags(write=False)
        if not (np.isfinite(self.resolution) and self.resolution > 0):
            raise ValueError(f"resolution must be a positive number of metres, got {self.resolution!r}")
        if self.unknown is not None:
            unk = np.asarray(self.unknown, dtype=bool)
            if unk.shape != occ.shape:
                raise ValueError(f"unknown has shape {unk.shape}, occupied has {occ.shape}")
            occ = occ | unk
            occ.setflags(write=False)
            object.__setattr__(self, "unknown", unk)
        object.__setattr__(self, "occupied", occ)
        object.__setattr__(self, "resolution", float(self.resolution))
        origin = tuple(float(v) for v in self.origin)
        if len(origin) != 2 or not np.isfinite(origin).all():
            raise ValueError(f"origin must be two finite numbers (x, y) in metres, got {self.origin!r}")
        object.__setattr__(self, "origin", origin)
        free = ~occ
        free.setflags(write=False)
        object.__setattr__(self, "free", free)

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)`` in cells."""
        return tuple(self.occupied.shape)

    @property
    def free_cells(self) -> int:
        """Number of free cells."""
        return int(self.free.sum())

    @property
    def size_m(self) -> tuple[float, float]:
        """``(width, height)`` in metres."""
        h, w = self.shape
        return (w * self.resolution, h * self.resolution)

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """The ``(row, col)`` of the world point ``(x, y)`` in metres (row 0 is the top row)."""
        h, _ = self.shape
        col = int(np.floor((x - self.origin[0]) / self.resolution))
        row = h - 1 - int(np.floor((y - self.origin[1]) / self.resolution))
        return row, col

    def cropped(self, margin: int = 1) -> "GridMap":
        """The map cut to the bounding box of its free cells plus ``margin`` obstacle cells."""
        rows, cols = np.nonzero(self.free)
        if rows.size == 0:
            return self
        r0, r1 = max(rows.min() - margin, 0), min(rows.max() + margin + 1, self.shape[0])
        c0, c1 = max(cols.min() - margin, 0), min(cols.max() + margin + 1, self.shape[1])
        ox = self.origin[0] + c0 * self.resolution
        oy = self.origin[1] + (self.shape[0] - r1) * self.resolution
        unk = None if self.unknown is None else self.unknown[r0:r1, c0:c1]
        return GridMap(self.occupied[r0:r1, c0:c1], self.resolution, (ox, oy), self.name, unk)

    def plot(self, ax=None):
        """Draw the map (obstacles dark) and return the axes."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        ax.imshow(self.occupied, cmap="gray_r", interpolation="nearest", vmin=0, vmax=1.6)
        ax.set_title(self.name or "grid map")
        ax.set_xticks([])
        ax.set_yticks([])
        return ax


def parse_moving_ai_map_text(text: str, path: str = "<string>", name: str = "") -> GridMap:
    """Parse the text of a Moving AI ``.map`` file.

    ``.``, ``G`` and ``S`` are free; ``@``, ``O``, ``T`` and ``W`` are obstacles.

    Examples
    --------
    >>> g = parse_moving_ai_map_text("type octile\\nheight 2\\nwidth 3\\nmap\\n..@\\n.T.\\n")
    >>> g.occupied.astype(int).tolist()
    [[0, 0, 1], [0, 1, 0]]
    """
    lines = text.splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if not line:
            continue
        if line == "map":
            break
        parts = line.split()
        if len(parts) != 2 or parts[0] not in ("type", "height", "width"):
            raise ParseError(path, i, f"expected 'type', 'height', 'width' or 'map', got {line!r}")
        header[parts[0]] = parts[1]
    else:
        raise ParseError(path, i or None, "no 'map' line")
    for key in ("height", "width"):
        if key not in header:
            raise ParseError(path, i, f"header has no {key!r}")
        if not header[key].isdigit() or int(header[key]) < 1:
            raise ParseError(path, i, f"{key} = {header[key]!r} is not a positive integer")
    h, w = int(header["height"]), int(header["width"])
    rows = lines[i:i + h]
    if len(rows) < h:
        raise ParseError(path, len(lines), f"expected {h} map rows, found {len(rows)}")
    extra = [k for k in range(i + h, len(lines)) if lines[k].strip()]
    if extra:
        raise ParseError(path, extra[0] + 1, f"more map rows than height = {h} "
                                             f"({h + len(extra)} non-empty rows after 'map')")
    grid = np.zeros((h, w), dtype=bool)
    for r, row in enumerate(rows):
        row = row.rstrip("\r\n")
        if len(row) != w:
            raise ParseError(path, i + r + 1, f"row has {len(row)} characters, width is {w}")
        bad = set(row) - _PASSABLE - _BLOCKED
        if bad:
            raise ParseError(path, i + r + 1, f"unknown map character(s) {''.join(sorted(bad))!r}")
        grid[r] = [ch in _BLOCKED for ch in row]
    return GridMap(grid, 1.0, (0.0, 0.0), name)


def read_moving_ai_map(path, resolution: float = 1.0) -> GridMap:
    """Read a Moving AI ``.map`` file; ``resolution`` sets the cell size in metres.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "t.map")
    >>> _ = open(p, "w").write("type octile\\nheight 1\\nwidth 2\\nmap\\n.@\\n")
    >>> read_moving_ai_map(p).shape
    (1, 2)
    """
    path = Path(path)
    g = parse_moving_ai_map_text(read_text(path), str(path), path.stem)
    return GridMap(g.occupied, resolution, g.origin, g.name)


def _read_yaml_keys(path: Path) -> dict[str, str]:
    out: dict[str, str] = {}
    for n, raw in enumerate(read_text(path).splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        key, sep, value = line.partition(":")
        if not sep or not key.strip():
            raise ParseError(path, n, f"expected 'key: value', got {raw.strip()!r}")
        out[key.strip()] = (value.strip(), n)
    return out


def _read_pgm(path: Path) -> np.ndarray:
    data = path.read_bytes()
    tokens: list[bytes] = []
    pos = 0
    line = 1
    # header: magic, width, height, maxval, separated by whitespace and # comments
    while len(tokens) < 4:
        if pos >= len(data):
            raise ParseError(path, line, "truncated PGM header")
        ch = data[pos:pos + 1]
        if ch == b"#":
            end = data.find(b"\n", pos)
            pos = len(data) if end < 0 else end
            continue
        if ch.isspace():
            line += ch == b"\n"
            pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos])
    magic = tokens[0]
    if magic not in (b"P5", b"P2"):
        raise ParseError(path, 1, f"not a PGM file (magic {magic!r}, expected P5 or P2)")
    try:
        w, h, maxval = (int(t) for t in tokens[1:4])
    except ValueError:
        raise ParseError(path, line, f"bad PGM size or maxval {tokens[1:4]!r}") from None
    if w < 1 or h < 1 or not (0 < maxval < 65536):
        raise ParseError(path, line, f"bad PGM size {w}x{h} or maxval {maxval}")
    if magic == b"P5":
        pos += 1  # the single whitespace after maxval
        dtype = np.uint8 if maxval < 256 else np.dtype(">u2")
        need = w * h * np.dtype(dtype).itemsize
        if len(data) - pos < need:
            raise ParseError(path, line + 1, f"PGM pixel data has {len(data) - pos} bytes, expected {need}")
        img = np.frombuffer(data, dtype=dtype, count=w * h, offset=pos).reshape(h, w)
    else:
        try:
            vals = np.array(data[pos:].split(), dtype=np.int64)
        except ValueError:
            raise ParseError(path, line + 1, "non-integer pixel in ASCII PGM") from None
        if vals.size != w * h:
            raise ParseError(path, line + 1, f"ASCII PGM has {vals.size} pixels, expected {w * h}")
        img = vals.reshape(h, w)
    return img.astype(float) / maxval


def read_ros_map(yaml_path) -> GridMap:
    """Read a ROS ``map_server`` occupancy grid (``.yaml`` naming a ``.pgm`` image).

    A pixel of brightness ``v`` in [0, 1] has occupancy ``p = 1 - v`` (``negate: 0``) or ``p = v``
    (``negate: 1``); it is occupied when ``p > occupied_thresh``, free when ``p < free_thresh``, and
    unknown otherwise (the trinary mode).  Unknown pixels are outside the mapped world: they are
    obstacles, and also kept in ``GridMap.unknown``.

    Raises
    ------
    instances.ParseError
        A missing key, a bad value or a malformed image, with the file and line.
    """
    yaml_path = Path(yaml_path)
    keys = _read_yaml_keys(yaml_path)
    for k in ("image", "resolution", "origin", "occupied_thresh", "free_thresh"):
        if k not in keys:
            raise ParseError(yaml_path, None, f"missing key {k!r}")

    def number(k):
        v, n = keys[k]
        try:
            x = float(v)
        except ValueError:
            raise ParseError(yaml_path, n, f"{k} = {v!r} is not a number") from None
        if not np.isfinite(x):
            raise ParseError(yaml_path, n, f"{k} = {v!r} is not finite")
        return x

    res = number("resolution")
    if not res > 0:
        raise ParseError(yaml_path, keys["resolution"][1], f"resolution = {res} must be positive")
    occ_t, free_t = number("occupied_thresh"), number("free_thresh")
    for k, t in (("occupied_thresh", occ_t), ("free_thresh", free_t)):
        if not 0.0 <= t <= 1.0:
            raise ParseError(yaml_path, keys[k][1], f"{k} = {t} is outside [0, 1]")
    if free_t > occ_t:
        raise ParseError(yaml_path, keys["free_thresh"][1],
                         f"free_thresh = {free_t} exceeds occupied_thresh = {occ_t}")
    negate = number("negate") if "negate" in keys else 0
    if negate not in (0, 1):
        raise ParseError(yaml_path, keys["negate"][1], f"negate = {negate} must be 0 or 1")
    ov, on = keys["origin"]
    try:
        origin = [float(t) for t in ov.strip("[]").split(",")]
        assert len(origin) >= 2
    except (ValueError, AssertionError):
        raise ParseError(yaml_path, on, f"origin = {ov!r} is not a list [x, y, yaw]") from None
    if not np.isfinite(origin).all():
        raise ParseError(yaml_path, on, f"origin = {ov!r} is not finite")
    image = Path(keys["image"][0].strip("'\""))
    image = image if image.is_absolute() else yaml_path.parent / image
    if not image.is_file():
        raise ParseError(yaml_path, keys["image"][1], f"image file {image} does not exist")
    v = _read_pgm(image)
    p = v if negate else 1.0 - v
    occupied = p > occ_t
    unknown = ~occupied & ~(p < free_t)
    name = yaml_path.stem if yaml_path.stem != "map" else yaml_path.parent.name
    return GridMap(occupied, res, tuple(origin[:2]), name, unknown)


def read_grid_map(path, **kw) -> GridMap:
    """Read a ``.map`` (Moving AI) or ``.yaml`` (ROS) grid map by its extension."""
    path = Path(path)
    if path.suffix == ".map":
        return read_moving_ai_map(path, **kw)
    if path.suffix in (".yaml", ".yml"):
        return read_ros_map(path, **kw)
    raise ValueError(f"path {str(path)!r}: unknown grid map extension {path.suffix!r} (use .map or .yaml)")


def rasterize_free_space(free_space, resolution: float, name: str = "") -> GridMap:
    """Rasterise a polygonal free space (a shapely polygon, or a ``PolygonMap``) at ``resolution``.

    A cell is free when its centre lies in the free space; the grid covers the bounding box.

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> room = Polygon([(0, 0), (4, 0), (4, 2), (0, 2)], [[(1, 0.5), (2, 0.5), (2, 1.5), (1, 1.5)]])
    >>> g = rasterize_free_space(room, 0.5)
    >>> g.shape, g.free_cells
    ((4, 8), 28)
    """
    import shapely

    geom = getattr(free_space, "free_space", free_space)
    if not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be positive, got {resolution!r}")
    x0, y0, x1, y1 = geom.bounds
    w = max(int(np.ceil((x1 - x0) / resolution)), 1)
    h = max(int(np.ceil((y1 - y0) / resolution)), 1)
    xs = x0 + (np.arange(w) + 0.5) * resolution
    ys = y0 + (np.arange(h)[::-1] + 0.5) * resolution  # row 0 at the top
    X, Y = np.meshgrid(xs, ys)
    inside = shapely.contains_xy(geom, X.ravel(), Y.ravel()).reshape(h, w)
    return GridMap(~inside, resolution, (x0, y0), name or getattr(free_space, "name", ""))


def office_map(rooms_x: int = 4, rooms_y: int = 2, room_size: int = 10, corridor: int = 4, door: int = 3,
               extra_doors: float = 0.3, resolution: float = 0.25, seed: int | None = None) -> GridMap:
    """A seeded office-like building: ``rooms_y`` rows of ``rooms_x`` rooms along corridors.

    Rows of rooms alternate with horizontal corridors ``corridor`` cells wide, joined by a vertical
    corridor along the left side; every room has a door of ``door`` cells to an adjacent corridor at
    a random place; with probability ``extra_doors`` a room also gets a door to its right-hand
    neighbour.  Walls are one cell thick; the outer wall closes the building.

    Examples
    --------
    >>> g = office_map(rooms_x=2, rooms_y=1, room_size=6, seed=1)
    >>> g.shape
    (13, 20)
    >>> bool(g.occupied[0].all() and g.occupied[-1].all())
    True
    """
    for k, v in (("rooms_x", rooms_x), ("rooms_y", rooms_y), ("room_size", room_size), ("corridor", corridor),
                 ("door", door)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            raise TypeError(f"{k} must be an integer number of cells, got {v!r}")
    if min(rooms_x, rooms_y) < 1:
        raise ValueError(f"rooms_x and rooms_y must be >= 1, got {rooms_x}, {rooms_y}")
    if not (isinstance(extra_doors, (int, float, np.integer, np.floating)) and 0 <= extra_doors <= 1):
        raise ValueError(f"extra_doors must be a probability in [0, 1], got {extra_doors!r}")
    cells = (rooms_y * (room_size + 1) + rooms_y * (corridor + 1) + 1) * (corridor + rooms_x * (room_size + 1) + 2)
    if cells > 10 ** 8:
        raise ValueError(f"office_map: too large: {cells:.3g} cells (at most 1e8)")
    if room_size < door + 2 or corridor < 1 or door < 1:
        raise ValueError(f"room_size ({room_size}) must exceed door ({door}) + 1 and corridor, door >= 1")
    rng = np.random.default_rng(seed)
    n_corr = (rooms_y + 1) // 2
    H = rooms_y * (room_size + 1) + n_corr * (corridor + 1) + 1
    x0 = corridor + 1  # the vertical corridor occupies columns 1..corridor
    W = x0 + rooms_x * (room_size + 1) + 1
    occ = np.ones((H, W), dtype=bool)
    occ[1:H - 1, 1:1 + corridor] = False
    r = 1
    room_rows: list[tuple[int, int]] = []  # (top row, corridor row top) per room row
    corridor_rows: list[int] = []
    for band in range(rooms_y):
        room_rows.append(r)
        r += room_size + 1
        if band % 2 == 0:
            corridor_rows.append(r)
            r += corridor + 1
    for top in corridor_rows:
        occ[top:top + corridor, 1:W - 1] = False
    for bi, top in enumerate(room_rows):
        below = top + room_size + 1 in corridor_rows  # corridor right below this room row
        for ci in range(rooms_x):
            left = x0 + 1 + ci * (room_size + 1)
            occ[top:top + room_size, left:left + room_size] = False
            off = int(rng.integers(0, room_size - door + 1))
            wall = top + room_size if below else top - 1
            occ[wall, left + off:left + off + door] = False
            if ci < rooms_x - 1 and rng.random() < extra_doors:
                o2 = int(rng.integers(0, room_size - door + 1))
                occ[top + o2:top + o2 + door, left + room_size] = False
    return GridMap(occ, resolution, (0.0, 0.0), f"office-{rooms_x}x{rooms_y}-s{seed}")
