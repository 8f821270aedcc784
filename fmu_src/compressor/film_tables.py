"""Impedance tables of the finite-length bearing: the Reynolds solver's film, computed once per L/D.

For a given eccentricity the film pressure is positively homogeneous of degree 1 in the squeeze
velocity W = (W_r, W_t) (reynolds.py), so the force and the peak pressure are |W| times functions
of (eps, alpha), alpha = atan2(W_t, W_r) the direction of W:

    (F_r, F_t) = 12 mu R^4 / c^3 |W| (f_r, f_t)(eps, alpha),   p_max = 12 mu R^2 / c^3 |W| g(eps, alpha),

and the peak lies at the film angle phi_p(eps, alpha). A table holds, on a uniform grid of
u = -ln(1 - eps) (nodes crowd toward the wall, where the film stiffens as a power of 1 - eps) and
of alpha (periodic), the values (1 - eps)^2 (f_r, f_t, g) (bounded up to the wall) and
(cos phi_p, sin phi_p). They are read by bicubic convolution (Catmull-Rom: C1, exact for cubics;
the alpha derivative is analytic, which gives the exact damping dF/dW). Beyond the last node
(eps > EPS_MAX) is never read: the film's eccentricity stops there (films/finite.py,
bearings.py), where the asperities carry the load.

Tables are computed by `reynolds.py` on first use and kept in the user cache
($XDG_CACHE_HOME or ~/.cache)/compressor-fmu/film-tables/, one file per L/D (6 digits), region and
grid, named with a hash of the solver's and this module's source, so a stale table is never read.
"""
from __future__ import annotations

from dataclasses import dataclass
import hashlib
import math
from pathlib import Path
import zipfile
import zlib

import numpy as np

from . import reynolds
from .cache import save_npz, user_cache
from .errors import ParameterError
from .interpolation import catmull_rom

EPS_MAX = 0.995          # last table node: films down to 0.5 % of the clearance
# nodes (in u = -ln(1 - eps) from 0 to -ln(1 - EPS_MAX), in alpha over 2 pi) per cavitation condition:
# the dynamic table costs 2 linear solves per eccentricity (0.5 s in all), the Reynolds one a PSOR
# solve per node (batched per eccentricity, ~70 s in all on a cold cache); interpolation errors in
# the README and tests/test_finite_bearing.py
TABLE_NODES = {"dynamic": (107, 96), "reynolds": (54, 96)}
RATIO_RANGE = (0.1, 2.0)  # L/D the tables are made for
QUANTITIES = ("f_r", "f_t", "g", "cos_phi_p", "sin_phi_p")
PAD = 3                  # padding nodes per axis: 1 before, 2 after (the 4-point stencil never wraps)


@dataclass(frozen=True)
class FilmTable:
    """One impedance table: `values[iu + 1, ia + 1, q]` at u = iu * du, alpha = ia * dalpha (q in
    QUANTITIES), padded by one node before and two after on both axes (alpha periodically, u by
    cubic extrapolation) so that a 4 x 4 stencil always reads inside the array."""

    ratio: float
    region: str
    n_circ: int
    n_axial: int
    du: float
    dalpha: float
    values: np.ndarray

    @property
    def n_u(self) -> int:
        return self.values.shape[0] - PAD

    @property
    def n_alpha(self) -> int:
        return self.values.shape[1] - PAD

    @property
    def nbytes(self) -> int:
        return self.values.nbytes


def _weights(t):
    """`catmull_rom`'s weights and their derivatives as two arrays."""
    w = catmull_rom(t)
    return np.array(w[:4]), np.array(w[4:])


def evaluate(table: FilmTable, eps: float, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """(values q, d q / d alpha) at (eps, alpha): two arrays over QUANTITIES, the first three
    unscaled back to f_r, f_t, g."""
    u = -math.log1p(-eps)
    u_end = (table.n_u - 1) * table.du
    beyond = max(u - u_end, 0.0)
    x = min(u, u_end) / table.du
    iu = min(int(x), table.n_u - 2)
    tu = x - iu
    a = (alpha / table.dalpha) % table.n_alpha
    ia = min(int(a), table.n_alpha - 1)
    ta = a - ia
    wu, dwu = _weights(tu)
    wa, dwa = _weights(ta)
    block = table.values[iu:iu + 4, ia:ia + 4, :]          # padded: node iu - 1 .. iu + 2
    along = np.tensordot(wu, block, axes=(0, 0))            # (4 alpha nodes, q)
    value = wa @ along
    d_alpha = (dwa @ along) / table.dalpha
    if beyond > 0.0:                                        # linear in u past the last node
        value = value + beyond * (wa @ np.tensordot(dwu, block, axes=(0, 0))) / table.du
        d_alpha = d_alpha + beyond * (dwa @ np.tensordot(dwu, block, axes=(0, 0))) / (table.du * table.dalpha)
    unscale = 1.0 / (1.0 - eps) ** 2
    value[:3] *= unscale
    d_alpha[:3] *= unscale
    return value, d_alpha


def _node_values(ratio, region, eps, alphas, n_circ, n_axial):
    """QUANTITIES (scaled) at one eccentricity for every direction in alphas: (n_alpha, 5)."""
    grid = reynolds.ReynoldsGrid(eps, ratio, n_circ, n_axial, periodic=(region == "dynamic"))
    if region == "dynamic":   # all directions at once: the clipped sums of the two basis solutions
        fields = np.maximum(np.cos(alphas)[:, None, None] * grid.basis_c + np.sin(alphas)[:, None, None] * grid.basis_s, 0.0)
        solutions = [grid.summary(p) for p in fields]
    else:                     # all directions in one batch of PSOR sweeps
        fields, _ = grid.psor_batch(np.cos(alphas), np.sin(alphas))
        solutions = [grid.summary(p) for p in fields]
    scale = (1.0 - eps) ** 2
    return np.array([(fr * scale, ft * scale, top * scale, math.cos(where), math.sin(where))
                     for fr, ft, top, where in solutions])


def build_table(ratio: float, region: str, n_circ: int = reynolds.N_CIRC, n_axial: int = reynolds.N_AXIAL,
                n_u: int | None = None, n_alpha: int | None = None, eps_max: float = EPS_MAX) -> FilmTable:
    """Compute a `FilmTable` by the Reynolds solver (n_u x n_alpha solves; default TABLE_NODES)."""
    n_u = n_u or TABLE_NODES[region][0]
    n_alpha = n_alpha or TABLE_NODES[region][1]
    du = -math.log1p(-eps_max) / (n_u - 1)
    dalpha = 2.0 * math.pi / n_alpha
    alphas = dalpha * np.arange(n_alpha)
    core = np.stack([_node_values(ratio, region, -math.expm1(-du * i), alphas, n_circ, n_axial) for i in range(n_u)])
    padded = np.empty((n_u + PAD, n_alpha + PAD, len(QUANTITIES)))
    padded[1:n_u + 1, 1:n_alpha + 1] = core
    padded[1:n_u + 1, 0] = core[:, -1]                 # alpha periodic
    padded[1:n_u + 1, n_alpha + 1:] = core[:, :2]
    padded[0] = 3.0 * padded[1] - 3.0 * padded[2] + padded[3]            # u: cubic extrapolation
    padded[n_u + 1] = 3.0 * padded[n_u] - 3.0 * padded[n_u - 1] + padded[n_u - 2]
    padded[n_u + 2] = 3.0 * padded[n_u + 1] - 3.0 * padded[n_u] + padded[n_u - 1]
    return FilmTable(ratio, region, n_circ, n_axial, du, dalpha, padded)


def ratio_key(ratio: float) -> float:
    """L/D rounded to the 6 digits a table is made for."""
    return float(f"{ratio:.6g}")


def check_ratio(ratio: float, name: str = "bearing") -> list[str]:
    """Problems with an L/D for the finite model (list of strings)."""
    lo, hi = RATIO_RANGE
    if not lo <= ratio <= hi:
        return [f"{name}: L/D = {ratio:.4g} outside the finite model's range [{lo}, {hi}]"]
    return []


def _source_digest():
    here = Path(__file__).resolve().parent
    text = (here / "reynolds.py").read_bytes() + (here / "film_tables.py").read_bytes()
    return hashlib.sha256(text).hexdigest()[:12]


# read at import: inside an FMU the package folder may be gone by the time a table is first asked
# for (a host that removes an extracted FMU keeps its imported modules: README, two builds)
SOURCE_DIGEST = _source_digest()


def cache_dir() -> Path:
    return user_cache() / "film-tables"


def cache_path(ratio: float, region: str, n_circ: int = reynolds.N_CIRC, n_axial: int = reynolds.N_AXIAL) -> Path:
    n_u, n_alpha = TABLE_NODES[region]
    return cache_dir() / (f"finite-{region}-LD{ratio_key(ratio):.6g}-{n_circ}x{n_axial}-{n_u}x{n_alpha}-"
                          f"{SOURCE_DIGEST}.npz")


_LOADED = {}


def _read_cached(path: Path, ratio: float, region: str) -> FilmTable | None:
    """The table cached at `path` for (ratio, region), or None where the file does not load (truncated,
    damaged, not a zip) or holds other contents than such a table (another dtype, shape, grid or a
    value that is not finite): such an entry is not used, and the caller replaces it."""
    n_u, n_alpha = TABLE_NODES[region]
    try:
        with np.load(path) as data:
            values = np.ascontiguousarray(data["values"])
            n_circ, n_axial = int(data["n_circ"]), int(data["n_axial"])
            du, dalpha = float(data["du"]), float(data["dalpha"])
    except (OSError, EOFError, KeyError, ValueError, TypeError, zipfile.BadZipFile, zlib.error):
        return None
    if (values.dtype != np.float64 or values.shape != (n_u + PAD, n_alpha + PAD, len(QUANTITIES))
            or (n_circ, n_axial) != (reynolds.N_CIRC, reynolds.N_AXIAL)
            or du != -math.log1p(-EPS_MAX) / (n_u - 1) or dalpha != 2.0 * math.pi / n_alpha
            or not np.all(np.isfinite(values))):
        return None
    return FilmTable(ratio, region, n_circ, n_axial, du, dalpha, values)


def table_for(ratio: float, region: str) -> FilmTable:
    """The table of L/D `ratio` and cavitation condition `region`: from memory, the user cache, or
    computed now (and cached; an unwritable cache only costs the computation next time)."""
    problems = check_ratio(ratio)
    if region not in reynolds.REGIONS:
        problems.append(f"bearing: region of the finite model must be one of {reynolds.REGIONS}, got {region!r}")
    if problems:
        raise ParameterError(problems, source="finite bearing")
    key = (ratio_key(ratio), region)
    if key in _LOADED:
        return _LOADED[key]
    path = cache_path(*key)
    table = _read_cached(path, *key) if path.is_file() else None   # None: computed again and replaced below
    if table is None:
        table = build_table(*key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            save_npz(path, values=table.values, du=table.du, dalpha=table.dalpha, n_circ=table.n_circ,
                     n_axial=table.n_axial)
        except OSError:   # a cache that is not writable: the table is computed again next time
            pass
    _LOADED[key] = table
    return table
