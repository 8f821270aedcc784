"""The finite-length bearing model (bearings.py model="finite"): impedance tables against the direct
Reynolds solve, exact damping, equilibrium, errors.

The reference for the tables is the solver of reynolds.py (tests/test_reynolds.py checks it against
Raimondi & Boyd and the short/long limits): the table model must reproduce it at states it was not
built at, squeeze and whirl included.
"""
import math

import numpy as np
import pytest

from compressor import film_tables, reynolds
from compressor.bearings import JournalBearing
from compressor.errors import MetalContactError, ParameterError

R, L, C, MU, W = 8e-3, 8e-3, 15e-6, 0.005, 313.0


def finite(region="dynamic", length=L):
    return JournalBearing(R, length, C, MU, "finite", region, None, "upper")


def random_states(count, seed):
    """(x, y, vx, vy, omega): eccentricity 0..0.99, squeeze velocities up to ~omega c, whirl both ways."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        eps, att = rng.uniform(0.0, 0.99), rng.uniform(0.0, 2 * math.pi)
        vx, vy = rng.normal(0.0, 3e-3, 2)
        out.append((eps * C * math.cos(att), eps * C * math.sin(att), vx, vy, rng.uniform(-50.0, 330.0)))
    return out


def direct(bearing, state):
    """Force (N) and p_max (Pa) of the direct Reynolds solve at a journal state."""
    eps, _, _, cr, sr, wr, wt = bearing._polar(*state)
    s = reynolds.solve(eps, wr, wt, bearing.length_ratio, bearing.region)
    k = 12.0 * MU * R ** 4 / C ** 3
    fx, fy = k * (s.force_r * cr - s.force_t * sr), k * (s.force_r * sr + s.force_t * cr)
    return fx, fy, 12.0 * MU * R ** 2 / C ** 3 * s.p_max


def table_errors(region, count, seed, length=L):
    b = finite(region, length)
    force, peak = [], []
    for state in random_states(count, seed):
        fx, fy, p_max = direct(b, state)
        gx, gy = b.force(*state)
        force.append(math.hypot(gx - fx, gy - fy) / math.hypot(fx, fy))
        peak.append(abs(b.film(*state).p_max - p_max) / p_max)
    return np.array(force), np.array(peak)


def test_dynamic_table_matches_the_direct_solve_at_random_states():
    force, peak = table_errors("dynamic", 80, seed=11)
    # measured at these 80 states: force 5.7e-4 max (median 5.5e-5), p_max 2.4e-3 max (median
    # 1.7e-5); the bounds are ~1.5x those
    assert force.max() < 1e-3 and np.median(force) < 1e-4, (force.max(), np.median(force))
    assert peak.max() < 3.5e-3 and np.median(peak) < 5e-5, (peak.max(), np.median(peak))


@pytest.mark.parametrize("ratio", [0.1, 2.0])
def test_tables_at_the_ends_of_the_l_over_d_range_match_the_direct_solve(ratio):
    force, peak = table_errors("dynamic", 20, seed=13, length=2 * R * ratio)
    assert force.max() < 3e-3 and peak.max() < 5e-3, (force.max(), peak.max())


@pytest.mark.slow
def test_reynolds_table_matches_the_direct_solve_at_random_states():
    # the Reynolds table is coarser in eps (54 x 96 nodes: a PSOR solve each, ~70 s to build);
    # measured: force 3.6e-3 max (median 1.2e-4), p_max 8.6e-3 max (median 9e-5; the peak near the
    # rupture line is sharp in the direction of W, which the table's 96 directions resolve)
    force, peak = table_errors("reynolds", 60, seed=12)
    assert force.max() < 1e-2 and np.median(force) < 1e-3, (force.max(), np.median(force))
    assert peak.max() < 2e-2 and np.median(peak) < 1e-3, (peak.max(), np.median(peak))


def test_damping_is_the_exact_velocity_derivative_and_stiffness_consistent():
    b = finite()
    for state in [(6e-6, 4e-6, 2e-3, -1e-3, W), (-1.1e-5, 3e-6, -1e-3, 4e-3, W), (2e-6, -1e-6, 1e-3, 1e-3, 0.0)]:
        k, c = b.jacobian(*state)
        for j in range(2):
            dv = 1e-6 * max(abs(state[2 + j]), 1e-3)
            sp, sm = list(state), list(state)
            sp[2 + j] += dv
            sm[2 + j] -= dv
            fp, fm = b.force(*sp), b.force(*sm)
            for i in range(2):
                assert -(fp[i] - fm[i]) / (2 * dv) == pytest.approx(c[i, j], rel=1e-5, abs=1e-7 * np.abs(c).max())
            dx = 1e-10
            sp, sm = list(state), list(state)
            sp[j] += dx
            sm[j] -= dx
            fp, fm = b.force(*sp), b.force(*sm)
            for i in range(2):
                assert -(fp[i] - fm[i]) / (2 * dx) == pytest.approx(k[i, j], rel=1e-3, abs=1e-3 * np.abs(k).max())


def test_force_is_homogeneous_in_the_squeeze_velocity_and_damps_pure_squeeze():
    b = finite()
    x, y, vx, vy = 7e-6, -3e-6, 1e-3, 2e-3
    f1 = b.force(x, y, vx, vy, 0.0)
    f3 = b.force(x, y, 3 * vx, 3 * vy, 0.0)
    assert f3 == pytest.approx((3 * f1[0], 3 * f1[1]), rel=1e-12)
    assert f1[0] * vx + f1[1] * vy < 0.0


def test_finite_lies_between_short_and_long_and_tends_to_short_when_narrow():
    # at any L/D the finite film carries less than both closed forms (each drops a term that
    # relieves the pressure); at L/D = 0.1 it is within 5 % of the short bearing at eps = 0.6
    for ratio in (0.1, 0.5, 1.0):
        length = 2 * R * ratio
        fin = math.hypot(*finite(length=length).force(0.6 * C, 0.0, 0.0, 0.0, W))
        short = math.hypot(*JournalBearing(R, length, C, MU, "short").force(0.6 * C, 0.0, 0.0, 0.0, W))
        long_ = math.hypot(*JournalBearing(R, length, C, MU, "long").force(0.6 * C, 0.0, 0.0, 0.0, W))
        assert fin < short and fin < long_
        if ratio == 0.1:
            assert fin == pytest.approx(short, rel=0.05)


def test_equilibrium_carries_the_load():
    b = finite()
    for load in [(85.0, 0.0), (-300.0, 450.0)]:
        x, y = b.equilibrium(*load, W)
        fx, fy = b.force(x, y, 0.0, 0.0, W)
        assert (fx, fy) == pytest.approx((-load[0], -load[1]), rel=1e-8, abs=1e-8)


def test_pressure_field_and_film_outputs_agree():
    b = finite()
    state = (6e-6, 8e-6, 1e-3, -2e-3, W)
    f = b.film(*state)
    angle, z, p = b.pressure(*state, n_circ=2001, n_axial=21)
    assert p.shape == (21, 2001) and p.min() >= 0.0
    assert p.max() == pytest.approx(f.p_max, rel=3e-3)
    assert (angle[np.argmax(p.max(axis=0))] - b.angles(*state)[2] + math.pi) % (2 * math.pi) - math.pi == pytest.approx(0.0, abs=0.02)
    assert np.allclose(p[[0, -1]], 0.0)   # ambient at both ends


def test_friction_torque_is_petroffs_when_concentric():
    petroff = 2 * math.pi * MU * W * R ** 3 * L / C
    assert finite().film(0.0, 0.0, 0.0, 0.0, W).friction_torque == pytest.approx(petroff, rel=1e-12)


@pytest.mark.slow
def test_friction_torque_matches_raimondi_and_boyds_friction_variable():
    # Raimondi & Boyd, L/D = 1/2 (tests/test_reynolds.py for the source): (R/c) f = T / (c W) at
    # the equilibrium eccentricity of the load whose Sommerfeld number the table gives
    b = finite("reynolds")
    n = W / (2 * math.pi)
    for eps, sommerfeld, friction in ((0.2, 2.03, 40.9), (0.6, 0.319, 8.10), (0.8, 0.0923, 3.26)):
        load = (R / C) ** 2 * MU * n * 2 * R * L / sommerfeld
        x, y = b.equilibrium(load, 0.0, W)
        assert math.hypot(x, y) / C == pytest.approx(eps, abs=0.01)
        torque = b.film(x, y, 0.0, 0.0, W).friction_torque
        assert torque / (C * load) == pytest.approx(friction, rel=0.02)


def test_contact_and_bad_parameters_are_clear_errors():
    with pytest.raises(ParameterError, match=r"L/D = 3 outside the finite model's range \[0.1, 2"):
        JournalBearing(R, 6 * R, C, MU, "finite")
    with pytest.raises(ParameterError, match="region: 'fixed' does not apply to the finite model"):
        JournalBearing(R, L, C, MU, "finite", "fixed")
    with pytest.raises(ParameterError, match="region: 'reynolds' does not apply to the short model"):
        JournalBearing(R, L, C, MU, "short", "reynolds")


def test_the_film_is_held_at_the_tables_end():
    """Past the last table node (EPS_MAX) the values are no solution of the Reynolds equation (at
    0.999 the radial force has the wrong sign, against the direct solve): the film's eccentricity
    stops at EPS_MAX, so under a pure squeeze (omega = 0) the force there is the tables' last one and
    still pushes the journal back, up to eccentricity 1 (smooth surfaces: MetalContactError there)."""
    wide = JournalBearing(R, L, 30e-6, MU, "finite", "dynamic", None, "upper")
    assert wide.eccentricity_limit == film_tables.EPS_MAX
    last = wide.force(film_tables.EPS_MAX * 30e-6, 0.0, 1e-3, 0.0, 0.0)
    assert last[0] < 0.0
    for eps in (0.5 * (1.0 + film_tables.EPS_MAX), 0.9999):
        assert wide.force(eps * 30e-6, 0.0, 1e-3, 0.0, 0.0) == last
    with pytest.raises(MetalContactError):
        wide.force(30e-6, 0.0, 1e-3, 0.0, 0.0)


def test_tables_are_cached_on_disk_and_read_back_identical(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(film_tables, "_LOADED", {})
    first = film_tables.table_for(0.37, "dynamic")
    files = list((tmp_path / "compressor-fmu" / "film-tables").iterdir())
    assert len(files) == 1 and "LD0.37" in files[0].name
    monkeypatch.setattr(film_tables, "_LOADED", {})
    again = film_tables.table_for(0.37, "dynamic")
    assert again is not first and np.array_equal(again.values, first.values)


def _damaged(good: bytes, kind: str) -> bytes:
    """A cache file's bytes damaged as a disk or an interrupted copy may leave them."""
    if kind == "truncated":
        return good[: len(good) // 2]
    if kind == "bit flipped":   # in the middle of the stored array: the zip's CRC (or the header) fails
        middle = len(good) // 2
        return good[:middle] + bytes([good[middle] ^ 0x10]) + good[middle + 1:]
    if kind == "zip header over garbage":
        return good[:30] + bytes(range(256)) * 8
    raise ValueError(kind)


@pytest.mark.parametrize("kind", ["truncated", "bit flipped", "zip header over garbage", "another dtype",
                                  "another shape"])
def test_a_damaged_or_foreign_cache_entry_is_computed_again_and_replaced(tmp_path, monkeypatch, kind):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(film_tables, "_LOADED", {})
    good = film_tables.table_for(0.37, "dynamic")
    path = film_tables.cache_path(0.37, "dynamic")
    if kind in ("another dtype", "another shape"):
        with open(path, "wb") as fh:
            np.savez(fh, values=good.values.astype(np.float32) if kind == "another dtype" else good.values[:-1],
                     du=good.du, dalpha=good.dalpha, n_circ=good.n_circ, n_axial=good.n_axial)
    else:
        path.write_bytes(_damaged(path.read_bytes(), kind))
    monkeypatch.setattr(film_tables, "_LOADED", {})
    again = film_tables.table_for(0.37, "dynamic")   # not BadZipFile, EOFError or a CRC error
    assert again.values.dtype == np.float64 and np.array_equal(again.values, good.values)
    monkeypatch.setattr(film_tables, "_LOADED", {})
    computed = []
    monkeypatch.setattr(film_tables, "build_table", lambda *a, **k: computed.append(a))
    replaced = film_tables.table_for(0.37, "dynamic")   # the entry was replaced: read, not computed
    assert not computed and np.array_equal(replaced.values, good.values)
