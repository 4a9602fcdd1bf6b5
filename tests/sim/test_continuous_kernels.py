"""The numba kernels of the continuous world agree with their plain-Python twins."""

import math

import numpy as np
import pytest

from gpvac.sim.continuous import kernels as K
from gpvac.sim.continuous import _reference as R

RES = 0.05


def random_raster(seed, shape=(16, 18), density=0.15):
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < density
    return occ, rng


@pytest.mark.parametrize("seed", range(4))
def test_disc_collision_agrees(seed):
    occ, rng = random_raster(seed)
    h, w = occ.shape[0] * RES, occ.shape[1] * RES
    for _ in range(300):
        x, y = rng.uniform(-0.1, w + 0.1), rng.uniform(-0.1, h + 0.1)
        r = rng.uniform(0.01, 0.3)
        assert K.disc_collides(occ, RES, x, y, r) == R.disc_collides(occ, RES, x, y, r)


@pytest.mark.parametrize("seed", range(4))
def test_ray_cast_agrees(seed):
    occ, rng = random_raster(seed, density=0.08)
    occp = K.pad_raster(occ)
    h, w = occ.shape[0] * RES, occ.shape[1] * RES
    for _ in range(300):
        x, y = rng.uniform(0, w), rng.uniform(0, h)
        a = rng.uniform(-math.pi, math.pi)
        m = rng.uniform(0.05, 1.5)
        assert K.cast_ray_padded(occp, RES, x, y, a, m) == pytest.approx(R.cast_ray(occ, RES, x, y, a, m), abs=1e-9)


def test_ray_cast_axis_aligned_and_outside_is_wall():
    occ = np.zeros((10, 10), dtype=bool)
    occp = K.pad_raster(occ)
    # from the middle of an empty raster, every direction ends at the raster's edge
    for a, expect in ((0.0, 0.25), (math.pi / 2, 0.25), (math.pi, 0.25), (-math.pi / 2, 0.25)):
        assert K.cast_ray_padded(occp, RES, 0.25, 0.25, a, 5.0) == pytest.approx(expect, abs=1e-12)
    assert K.cast_ray_padded(occp, RES, 0.25, 0.25, 0.0, 0.1) == 0.1
    assert K.cast_ray_padded(occp, RES, -0.01, 0.25, 0.0, 5.0) == 0.0  # from outside: in the wall
    occ[5, 5] = True
    assert K.cast_ray_padded(K.pad_raster(occ), RES, 0.275, 0.275, 0.3, 5.0) == 0.0


@pytest.mark.parametrize("seed", range(3))
def test_sense_agrees(seed):
    occ, rng = random_raster(seed, density=0.05)
    poses = rng.uniform(-0.2, 0.2, size=(7, 3))
    out_k, out_r = np.empty(7), np.empty(7)
    for _ in range(30):
        x, y, th = rng.uniform(0.2, 0.6), rng.uniform(0.2, 0.6), rng.uniform(-4, 4)
        K.sense_padded(K.pad_raster(occ), RES, x, y, th, poses, 2.0, out_k)
        R.sense(occ, RES, x, y, th, poses, 2.0, out_r)
        np.testing.assert_allclose(out_k, out_r, atol=1e-9)


@pytest.mark.parametrize("seed", range(3))
def test_footprint_marking_agrees(seed):
    occ, rng = random_raster(seed)
    reach = rng.random(occ.shape) < 0.7
    ck = rng.random(occ.shape) < 0.1
    cr = ck.copy()
    for _ in range(40):
        x0, y0, x1, y1 = rng.uniform(-0.2, 1.0, size=4)
        r = rng.uniform(0.02, 0.23)
        nk = K.mark_capsule(ck, reach, RES, x0, y0, x1, y1, r)
        nr = R.mark_capsule(cr, reach, RES, x0, y0, x1, y1, r)
        assert nk == nr
        assert np.array_equal(ck, cr)


@pytest.mark.parametrize("seed", range(3))
def test_footprint_marking_agrees_at_the_radius_and_in_sub_steps(seed):
    """mark_capsule passes over cells far from the segment's bounding box without its full test;
    the cells it keeps are the reference's where it matters most: centres exactly at the radius
    (segments and radii on the cell-centre lattice) and sub-step-sized capsules in a chain."""
    occ, rng = random_raster(seed)
    reach = rng.random(occ.shape) < 0.7
    ck = np.zeros(occ.shape, dtype=bool)
    cr = ck.copy()
    for _ in range(60):
        x0, y0 = (rng.integers(-4, 40, size=2) + 0.5) * RES
        x1, y1 = (x0, y0) if rng.random() < 0.3 else (rng.integers(-4, 40, size=2) + 0.5) * RES
        r = rng.integers(1, 10) * RES
        assert K.mark_capsule(ck, reach, RES, x0, y0, x1, y1, r) == R.mark_capsule(cr, reach, RES, x0, y0, x1, y1, r)
        assert np.array_equal(ck, cr)
    x, y = 0.4, 0.4
    for _ in range(200):
        dx, dy = rng.normal(0.0, 0.004, 2) * rng.choice([0.0, 1.0])
        nk = K.mark_capsule(ck, reach, RES, x, y, x + dx, y + dy, 0.22)
        assert nk == R.mark_capsule(cr, reach, RES, x, y, x + dx, y + dy, 0.22)
        x, y = min(max(x + dx, -0.1), 1.1), min(max(y + dy, -0.1), 1.1)
    assert np.array_equal(ck, cr)


@pytest.mark.parametrize("seed", range(3))
def test_cspace_fill_and_dilation_agree(seed):
    occ, _ = random_raster(seed, shape=(20, 22), density=0.04)
    r = 0.12
    free_k, free_r = K.cspace_free(occ, RES, r), R.cspace_free(occ, RES, r)
    assert np.array_equal(free_k, free_r)
    seeds = np.argwhere(free_k)
    if len(seeds) == 0:
        pytest.skip("no free c-space in this raster")
    i0, j0 = seeds[len(seeds) // 2]
    reach_k, reach_r = K.flood_fill4(free_k, i0, j0), R.flood_fill4(free_r, i0, j0)
    assert np.array_equal(reach_k, reach_r)
    assert np.array_equal(K.dilate_disc(reach_k, occ, RES, r), R.dilate_disc(reach_r, occ, RES, r))


@pytest.mark.parametrize("seed", range(3))
def test_advance_agrees(seed):
    rng = np.random.default_rng(seed)
    occ = np.zeros((30, 30), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[12:16, 14:18] = True           # a table in the middle
    reach = ~occ
    body = np.array([0.22, 0.30, 0.4, math.radians(100), 0.3, math.radians(100)])
    odo = np.array([1.01, 0.995, 0.005])
    sk = np.zeros(K.STATE_SIZE)
    sk[[K.S_X, K.S_Y, K.S_TH, K.S_OX, K.S_OY, K.S_OTH]] = (0.4, 0.4, 0.3, 0.4, 0.4, 0.3)
    sr = sk.copy()
    ck = np.zeros_like(occ)
    K.mark_capsule(ck, reach, RES, 0.4, 0.4, 0.4, 0.4, 0.22)  # the start disc, as the world sweeps it
    cr = ck.copy()
    for _ in range(50):
        v, w = rng.uniform(0.0, 0.4), rng.uniform(-1.0, 1.0)
        noise = rng.standard_normal((5, 2))
        nk = K.advance(occ, reach, ck, RES, sk, body, odo, v, w, 0.1, noise)
        nr = R.advance(occ, reach, cr, RES, sr, body, odo, v, w, 0.1, noise)
        assert nk == nr
        np.testing.assert_allclose(sk[:K.S_STILL], sr[:K.S_STILL], rtol=0, atol=1e-9)  # S_STILL: a kernel shortcut
        assert np.array_equal(ck, cr)
    assert sk[K.S_DIST] > 0.1
    assert sk[K.S_COLL] >= 1          # the comparison covered contact and stalls too


def test_lights_skipped_in_the_open_read_what_their_rays_read():
    """sense_lights with the light-free raster gives the ranges of casting every ray, from
    poses near and far from obstacles (and it does skip rays: most of the room is open)."""
    from gpvac.sim.continuous import PIONEER1_BODY, light_poses_for

    rng = np.random.default_rng(9)
    occ = np.zeros((60, 80), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[20:26, 30:37] = True
    poses = np.array(light_poses_for(PIONEER1_BODY.radius), dtype=float)
    free = K.light_free_raster(occ, RES, poses, 0.3048)
    assert 0.2 < free.mean() < 0.9
    occp = K.pad_raster(occ)
    world = K.WorldArrays(occ, occp, free, K.row_counts(occ), ~occ, RES, 0, free)
    a, b = np.empty(8), np.empty(8)
    skipped = 0
    for _ in range(3000):
        x, y, th = rng.uniform(0.25, 3.75), rng.uniform(0.25, 2.75), rng.uniform(-math.pi, math.pi)
        K.sense_lights(world, x, y, th, poses, 0.3048, a)
        K.sense_padded(occp, RES, x, y, th, poses, 0.3048, b)
        assert np.array_equal(a, b)
        skipped += bool(free[int(y / RES), int(x / RES)])
    assert skipped > 500


def test_advance_shortcuts_change_nothing():
    """advance_safe with the safe raster, through stops and turns in place, gives the floats
    of the plain disc tests."""
    rng = np.random.default_rng(5)
    occ = np.zeros((40, 40), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[15:20, 18:24] = True
    reach = ~occ
    body = np.array([0.22, 0.30, 0.4, math.radians(100), 0.3, math.radians(100)])
    odo = np.array([1.01, 0.995, 0.005])
    safe = K.safe_raster(occ, RES, 0.22)
    rows = K.row_counts(occ)
    assert safe.any() and not safe[occ].any()
    sa = np.zeros(K.STATE_SIZE)
    sa[[K.S_X, K.S_Y, K.S_TH, K.S_OX, K.S_OY, K.S_OTH]] = (0.5, 0.5, 0.3, 0.5, 0.5, 0.3)
    sb = sa.copy()
    ca = np.zeros_like(occ)
    K.mark_capsule(ca, reach, RES, 0.5, 0.5, 0.5, 0.5, 0.22)
    cb = ca.copy()
    world = K.WorldArrays(occ, K.pad_raster(occ), safe, rows, reach, RES, int(reach.sum()), np.zeros((0, 0), bool))
    for step in range(200):
        v, w = (rng.uniform(0.0, 0.4), rng.uniform(-1.0, 1.0)) if step % 20 < 12 else (0.0, rng.uniform(-1, 1) * (step % 2))
        noise = rng.standard_normal((5, 2))
        na = K.advance_safe(world, ca, sa, body, odo, v, w, 0.1, noise)
        nb = K.advance(occ, reach, cb, RES, sb, body, odo, v, w, 0.1, noise)
        assert na == nb
        assert np.array_equal(sa, sb) and np.array_equal(ca, cb)
    assert sa[K.S_COLL] >= 1


def test_row_skipping_disc_test_gives_the_same_answers():
    rng = np.random.default_rng(4)
    occ = rng.random((30, 30)) < 0.05
    rows = K.row_counts(occ)
    for _ in range(2000):
        x, y, r = rng.uniform(-0.2, 30 * RES + 0.2), rng.uniform(-0.2, 30 * RES + 0.2), rng.uniform(0.01, 0.3)
        assert K.disc_collides_rows(occ, rows, RES, x, y, r) == K.disc_collides(occ, RES, x, y, r)


def test_rays_from_anywhere_agree_with_the_reference():
    # origins on and beyond the raster's edge, and axis-aligned rays, where the border matters
    rng = np.random.default_rng(9)
    occ = rng.random((40, 50)) < 0.08
    occp = K.pad_raster(occ)
    for _ in range(400):
        ox, oy = rng.uniform(-0.1, 50 * RES + 0.1), rng.uniform(-0.1, 40 * RES + 0.1)
        ang = rng.uniform(-math.pi, math.pi) if rng.random() < 0.8 else float(rng.integers(-2, 3)) * math.pi / 2
        assert K.cast_ray_padded(occp, RES, ox, oy, ang, 3.0) == pytest.approx(
            R.cast_ray(occ, RES, ox, oy, ang, 3.0), abs=1e-9)

def test_sonar_readings_kernel_is_the_worlds_echo_model():
    """K.sonar_readings (the drive-loop kernels' sonar) gives sonar_echoes' readings, draws the
    same numbers from the generator (its next draw is the same), and may write over its scratch;
    the ranges cover echoes, no echo and the close-range dropouts."""
    from gpvac.sim.continuous import PIONEER1_BODY, sonar_echoes

    body = PIONEER1_BODY
    rng = np.random.default_rng(11)
    lost = 0
    for trial in range(40):
        true = rng.uniform(0.0, body.sonar_max_range * 1.2, 16)
        true[true > body.sonar_max_range] = body.sonar_max_range
        noise = (0.0, 0.01, 0.2)[trial % 3]
        g_py, g_nb = np.random.default_rng(trial), np.random.default_rng(trial)
        want = sonar_echoes(true, g_py, body, noise)
        got, gauss = np.empty(16), np.empty(16)
        K.sonar_readings(true, g_nb, body.sonar_max_range, body.sonar_min_reliable, noise, gauss, got)
        assert np.array_equal(got, want)
        same = true.copy()
        K.sonar_readings(true, np.random.default_rng(trial), body.sonar_max_range, body.sonar_min_reliable, noise,
                         same, same)
        assert np.array_equal(same, want)
        assert g_py.random() == g_nb.random()
        lost += int(((true < body.sonar_min_reliable) & (want == body.sonar_max_range)).sum())
    assert lost > 0


def test_advance_drawn_draws_the_worlds_wheel_noise():
    """K.advance_drawn draws the wheel noise as ContinuousWorld.step does (standard_normal of
    shape (sub-steps, 2)) and then moves the robot as advance_safe does with that noise."""
    rng = np.random.default_rng(6)
    occ = np.zeros((30, 30), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    reach = ~occ
    body = np.array([0.22, 0.30, 0.4, math.radians(100), 0.3, math.radians(100)])
    odo = np.array([1.01, 0.995, 0.005])
    world = K.WorldArrays(occ, K.pad_raster(occ), K.safe_raster(occ, RES, 0.22), K.row_counts(occ), reach, RES,
                          int(reach.sum()), np.zeros((0, 0), bool))
    sa = np.zeros(K.STATE_SIZE)
    sa[[K.S_X, K.S_Y, K.S_TH, K.S_OX, K.S_OY, K.S_OTH]] = (0.6, 0.6, 0.2, 0.6, 0.6, 0.2)
    sb, ca, cb = sa.copy(), np.zeros_like(occ), np.zeros_like(occ)
    g_a, g_b = np.random.default_rng(9), np.random.default_rng(9)
    scratch = np.empty((5, 2))
    for _ in range(60):
        v, w = rng.uniform(0.0, 0.4), rng.uniform(-1.0, 1.0)
        na = K.advance_drawn(world, ca, sa, body, odo, v, w, 0.1, scratch, g_a)
        nb = K.advance_safe(world, cb, sb, body, odo, v, w, 0.1, g_b.standard_normal((5, 2)))
        assert na == nb and np.array_equal(sa, sb) and np.array_equal(ca, cb)
    assert sa[K.S_DIST] > 0.5 and sa[K.S_OX] != sa[K.S_X]  # it drove, and the odometry drifted
