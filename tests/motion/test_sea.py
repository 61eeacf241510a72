import numpy as np
import pytest
from scipy import integrate

from pipeline.motion import sea
from pipeline.motion.rao import Mode, Ship, rao
from pipeline.motion.spectrum import WaveSpectrum, cos2s

FFG7 = Ship(124.4, 13.7, 4.5, 5.14, (Mode(None, 1.0), Mode(None, 1.0), Mode(7.0, 0.3), Mode(10.0, 0.08), Mode(6.5, 0.3), Mode(None, 1.0)))
MU = np.deg2rad(60)
SCALE = np.array([0.01, 0.01, 0.01, 1, 1, 1])


def _spectrum(kind="bretschneider"):
    return WaveSpectrum(kind, 5.0, 12.4, 3.3)


@pytest.mark.parametrize("kind", ["bretschneider", "jonswap"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hs_recovered_from_amplitudes_within_1pct(kind, seed):
    comp = sea.components(_spectrum(kind), FFG7, MU, 256, seed)
    assert comp.hs == pytest.approx(5.0, rel=0.01)
    assert comp.omega.size == 256 and np.all(np.diff(comp.omega) > 0)


def test_spectral_moments_of_a_long_realisation():
    """m0 = var η and m2 = var η̇ of a 20 000 s record, against the continuous spectrum's moments."""
    s = _spectrum()
    comp = sea.components(s, FFG7, MU, 256, 3)
    t = np.arange(0, 20000, 0.5)
    eta, deta = sea.elevation(comp, t)
    assert np.var(eta) == pytest.approx(s.moment(0), rel=0.03)
    assert np.var(deta) == pytest.approx(s.moment(2), rel=0.03)


def _continuous_std(s: WaveSpectrum, ship: Ship, spread: float | None = None) -> np.ndarray:
    w = s.omega_p * np.geomspace(0.05, 200, 6001)
    if spread is None:
        h2 = np.abs(rao(w, MU, ship)) ** 2
    else:
        theta = np.linspace(-np.pi, np.pi, 181)
        d = cos2s(theta, spread)
        h2 = np.stack([np.abs(rao(w, MU + th, ship)) ** 2 for th in theta], 0)
        h2 = integrate.trapezoid(h2 * d[:, None, None], theta, axis=0)
    return np.sqrt(integrate.trapezoid(h2 * s(w)[:, None], w, axis=0))


@pytest.mark.slow
@pytest.mark.parametrize("spread", [None, 4.0])
def test_dof_std_over_many_seeds_matches_the_rao_integral(spread):
    s = _spectrum()
    expected = _continuous_std(s, FFG7, spread)
    t = np.arange(0, 600, 1.5)
    seeds = range(60)
    var = np.zeros(6)
    for seed in seeds:
        x, _, _ = sea.realise(sea.components(s, FFG7, MU, 256, seed, spreading_s=spread), t)
        var += np.mean(x**2, axis=0)
    std = np.sqrt(var / len(seeds))
    assert std == pytest.approx(expected, rel=0.03)


def test_table_std_matches_rao_integral_and_scaling():
    s = _spectrum()
    comp = sea.components(s, FFG7, MU, 256, 5, scale=SCALE)
    ref = sea.components(s, FFG7, MU, 256, 5)
    assert np.allclose(comp.amp, ref.amp * SCALE, rtol=1e-14, atol=0)
    assert np.allclose(comp.phase, ref.phase, rtol=0, atol=1e-12)
    assert comp.std() / SCALE == pytest.approx(_continuous_std(s, FFG7), rel=0.05)


def test_same_seed_identical_different_seed_different():
    s = _spectrum()
    a, _, _ = sea.ship_motion(sea.components(s, FFG7, MU, 64, 11, scale=SCALE), 20, 1, 0.01, 2, "a")
    b, _, _ = sea.ship_motion(sea.components(s, FFG7, MU, 64, 11, scale=SCALE), 20, 1, 0.01, 2, "b")
    c, _, _ = sea.ship_motion(sea.components(s, FFG7, MU, 64, 12, scale=SCALE), 20, 1, 0.01, 2, "c")
    assert np.array_equal(a.pose, b.pose) and np.array_equal(a.acc, b.acc)
    assert not np.allclose(a.pose, c.pose)


def test_velocity_and_acceleration_match_finite_differences():
    dt = 1e-3
    comp = sea.components(_spectrum(), FFG7, MU, 256, 7, scale=SCALE)
    traj, _, _ = sea.ship_motion(comp, 12.0, 1.0, dt, 3.0, "fd")
    scale = np.abs(traj.vel).max(0)
    assert np.all(np.abs(np.gradient(traj.pose, dt, axis=0) - traj.vel)[1:-1].max(0) < 1e-4 * scale)
    scale = np.abs(traj.acc).max(0)
    assert np.all(np.abs(np.gradient(traj.vel, dt, axis=0) - traj.acc)[1:-1].max(0) < 1e-3 * scale)


def test_fade_rest_and_table_reproduces_the_output_exactly():
    comp = sea.components(_spectrum(), FFG7, MU, 128, 8, scale=SCALE)
    traj, comp2, gains = sea.ship_motion(comp, 20.0, 1.0, 0.01, 4.0, "x")
    assert np.array_equal(gains, np.ones(6))
    for arr in (traj.pose, traj.vel, traj.acc):
        assert np.abs(arr[0]).max() == 0.0 and np.abs(arr[traj.t >= 20.0]).max() == 0.0
    back = sea.Components.from_frame(comp2.to_frame())
    again = sea.faded(back, 20.0, 1.0, 0.01, 4.0, "x")
    assert np.array_equal(again.pose, traj.pose) and np.array_equal(again.vel, traj.vel)


def test_target_range_is_met_exactly_and_gains_reported():
    comp = sea.components(_spectrum(), FFG7, MU, 128, 9, scale=SCALE)
    target = np.array([0.0135, 0.0914, 0.0773, *np.deg2rad([53.5, 8.48, 4.01])])
    traj, comp2, gains = sea.ship_motion(comp, 50.0, 1.0, 0.01, 5.0, "p", target)
    assert traj.peak_to_peak() == pytest.approx(target, rel=1e-12)
    assert np.allclose(comp2.amp, comp.amp * gains, rtol=1e-15, atol=0)
    assert np.all(gains > 0)


def test_spreading_changes_directions_but_keeps_hs():
    comp = sea.components(_spectrum(), FFG7, MU, 256, 4, spreading_s=10.0)
    assert comp.hs == pytest.approx(5.0, rel=0.01)
    assert np.std(comp.heading) > 0.1 and np.mean(comp.heading) == pytest.approx(MU, abs=0.1)
    long = sea.components(_spectrum(), FFG7, MU, 256, 4)
    assert np.array_equal(long.wave_phase, comp.wave_phase)  # independent random streams
    assert np.all(long.heading == MU)


def test_negative_encounter_components_are_present_and_finite():
    ship = Ship(124.4, 13.7, 4.5, 10.0, FFG7.modes)
    comp = sea.components(_spectrum(), ship, np.deg2rad(20), 256, 0)
    assert np.any(comp.omega_e < 0) and np.all(np.isfinite(comp.amp))


def test_one_component():
    comp = sea.components(_spectrum(), FFG7, MU, 1, 0)
    assert comp.omega.size == 1
    with pytest.raises(ValueError):
        sea.components(_spectrum(), FFG7, MU, 0, 0)


@pytest.mark.parametrize("grid", ["uniform", "jittered"])
def test_block_phasors_equal_the_direct_sum(grid):
    """realise's reused block phasors against Σ A cos(ω_e t + φ) and its derivatives evaluated directly, on a grid of
    several blocks (uniform: the phasors reused; jittered: recomputed per block)."""
    comp = sea.components(_spectrum(), FFG7, MU, 64, 3, scale=SCALE)
    t = np.arange(9001) * 0.004
    if grid == "jittered":
        t = t + np.random.default_rng(0).uniform(0.0, 0.001, t.size)
    arg = np.outer(t, comp.omega_e)[:, :, None] + comp.phase[None]
    we = comp.omega_e[:, None]
    direct = (np.einsum("tnj,nj->tj", np.cos(arg), comp.amp), np.einsum("tnj,nj->tj", -np.sin(arg), comp.amp * we),
              np.einsum("tnj,nj->tj", -np.cos(arg), comp.amp * we**2))
    for got, want in zip(sea.realise(comp, t, chunk=1000), direct, strict=True):
        assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))
