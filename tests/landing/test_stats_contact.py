"""The landing physics against independent closed forms: Wilson interval (scipy), the gear impact (the damped
oscillator's analytic solution), the plastic impact (momentum bookkeeping in world coordinates), the descent."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import binomtest

from pipeline.landing.contact import (
    descent_height,
    first_contact,
    gear_impact,
    gear_impact_closed_form,
    plastic_jump,
    top_centre,
)
from pipeline.landing.stats import CONTACT_MARGIN_S, Censor, summary, wilson
from pipeline.rig.parts import Drone, loaded
from pipeline.rig.rotation import euler_rate_matrix, rotation_rpy
from tests.rigs import preset


@pytest.mark.parametrize("k, n", [(0, 50), (1, 50), (25, 50), (48, 50), (50, 50), (3, 7)])
def test_wilson_matches_scipy(k, n):
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert wilson(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)


@pytest.mark.parametrize("k, n", [(0, 50), (0, 1), (50, 50), (7, 7)])
def test_wilson_is_exactly_0_or_1_at_the_ends(k, n):
    """k = 0: the interval's lower end is 0 (the formula's rounding gave 6.4e-18 at n = 50); k = n: the upper is 1."""
    lo, hi = wilson(k, n)
    assert (lo == 0.0) if k == 0 else (hi == 1.0)


def test_the_censored_wait_counts_each_landing_that_never_touched_down_at_its_limit():
    """Hover from 6 s, a 20 s wait, a 1 s descent to a 10 mm flare at 10 mm/s: a timeout counts 20 + 1 + 1 = 22 s, a
    descent at 10 s whose contact was not found 4 + 1 + CONTACT_MARGIN_S; the touchdown wait over the landed only."""
    censor = Censor.of({"hover": {"start_s": 6.0, "max_wait_s": 20.0},
                        "descent": {"time_s": 1.0, "flare_m": 0.01, "touchdown_speed_m_s": 0.01}})
    base = {"policy": "predictive", "roll": 0.0, "pitch": 0.0, "vz_rel": 0.0, "peak_tension": 10.0,
            "platform_err_deg": 0.0, "est_err_roll_deg": 0.0, "est_err_pitch_deg": 0.0, "p_decide": 0.9, "cause": ""}
    rows = [{**base, "wait_s": 3.0, "t_decide": 7.1, "failed": "", "success": True},
            {**base, "wait_s": np.nan, "t_decide": np.nan, "failed": "timeout", "success": False, "cause": "other"},
            {**base, "wait_s": np.nan, "t_decide": 10.0, "failed": "record", "success": False, "cause": "other"}]
    m = summary(rows, ["predictive"], censor)["predictive"]
    assert m["wait_mean_s"] == 3.0 and m["timeouts"] == 1
    assert m["wait_mean_censored_s"] == pytest.approx((3.0 + 22.0 + 4.0 + 1.0 + CONTACT_MARGIN_S) / 3)
    assert summary(rows, ["predictive"], None)["predictive"]["wait_mean_censored_s"] is None


def test_the_descent_never_dips_below_the_flare_and_climbs_only_when_fast():
    """h(s) − h_f = Δ(1−s)²(1+2s) + vT s²(1−s) ≥ 0 on the cubic part (s = τ/T); it rises above the hover height at the
    start iff vT > 3Δ (ḣ(s) = s (2vT − 6Δ + (6Δ − 3vT) s)/T): the touchdown-speed check's reason
    (pipeline.control.landing)."""
    h0, hf, T = 0.3, 0.01, 2.0
    tau = np.linspace(0.0, T, 20001)
    for vT_over_3d in (0.2, 1.0, 1.5, 3.0):
        v = vT_over_3d * 3 * (h0 - hf) / T
        h = descent_height(tau, h0, T, v, hf)[0]
        assert h.min() >= hf - 1e-15
        assert (h.max() > h0 + 1e-12) == (vT_over_3d > 1.0)


@pytest.mark.parametrize("v, k, c", [(0.02, 5000.0, 30.0), (0.5, 2e4, 10.0), (0.01, 800.0, 20.0)])
def test_gear_impulse_matches_the_damped_oscillator(v, k, c):
    num = gear_impact(v, 1.0, 0.858, k, c)
    exact = gear_impact_closed_form(v, 1.0, 0.858, k, c)
    assert num.impulse == pytest.approx(exact.impulse, rel=1e-3)
    assert num.duration == pytest.approx(exact.duration, rel=1e-3)
    assert num.restitution == pytest.approx(exact.restitution, abs=2e-3)
    mu = 1.0 * 0.858 / 1.858
    assert 0 < num.impulse <= 2 * mu * v          # between a plastic and an elastic impact


def test_descent_profile_ends_and_rates():
    h0, T, v, hf = 0.3, 1.0, 0.01, 0.01
    tau = np.linspace(0, 2.0, 20001)
    h, hd = descent_height(tau, h0, T, v, hf)
    assert h[0] == pytest.approx(h0) and hd[0] == pytest.approx(0.0, abs=1e-12)
    j = np.searchsorted(tau, T)
    assert h[j] == pytest.approx(hf, abs=1e-9) and hd[j] == pytest.approx(-v, abs=1e-9)
    assert np.allclose(np.gradient(h, tau)[1:-1], hd[1:-1], atol=2e-4)   # the rate is the profile's derivative
    assert np.all(np.diff(h) < 0)                                           # monotone: never climbs back


def test_contact_on_a_level_deck_is_the_flare_end():
    t = np.arange(0.0, 4.0, 1e-3)
    n = len(t)
    centre, normal = np.zeros((n, 3)), np.tile([0.0, 0.0, 1.0], (n, 1))
    feet = np.array([[0.06, 0.06], [-0.06, 0.06], [-0.06, -0.06], [0.06, -0.06]])
    c = first_contact(t, centre, normal, np.zeros((n, 2)), np.zeros(n), 0.5, 0.3, 1.0, 0.01, 0.01, feet)
    assert c.t == pytest.approx(0.5 + 1.0 + 0.01 / 0.01, abs=2e-3)
    assert c.vz_rel == pytest.approx(-0.01, rel=1e-6)


def test_contact_on_a_tilted_deck_comes_first_under_the_high_foot():
    t = np.arange(0.0, 4.0, 1e-3)
    n = len(t)
    roll = np.radians(4.0)
    pose = np.zeros((n, 6))
    pose[:, 3] = roll
    centre, normal = top_centre(pose, 0.0)
    feet = np.array([[0.06, 0.06], [-0.06, 0.06], [-0.06, -0.06], [0.06, -0.06]])
    c = first_contact(t, centre, normal, np.zeros((n, 2)), np.zeros(n), 0.0, 0.3, 1.0, 0.01, 0.01, feet)
    rise = 0.06 * np.tan(roll)                      # the deck under the y = +0.06 feet is this much higher
    assert c.t == pytest.approx(1.0 + (0.01 - rise) / 0.01, abs=2e-3)


def test_plastic_jump_conserves_momentum_and_angular_momentum():
    rig = preset("d0")
    drone = Drone(1.0, np.diag([0.010, 0.010, 0.018]), 0.04, np.array([[0.06, 0.06], [-0.06, 0.06], [-0.06, -0.06]]))
    both = loaded(rig, drone, "rigid")
    rng = np.random.default_rng(3)
    x = np.r_[rig.home, rng.uniform(-0.3, 0.3, 3), rng.normal(0, 0.05, 3), rng.normal(0, 0.3, 3)]
    v_d = np.array([0.01, -0.02, -0.05])
    x1 = plastic_jump(x, rig, both, v_d)

    def bodies(state, parts):
        R = rotation_rpy(state[3:6])[0]
        w = euler_rate_matrix(state[3:6][None])[0] @ state[9:]
        return [(m, state[:3] + R @ c, state[6:9] + np.cross(w, R @ c), R @ inertia @ R.T @ w)
                for m, c, inertia in parts]
    top = rig.platform_box[2] + drone.com_height_m
    before = bodies(x, [(rig.mass, np.asarray(rig.com), np.asarray(rig.inertia))])
    R0 = rotation_rpy(x[3:6])[0]
    before.append((1.0, x[:3] + R0 @ np.array([0.0, 0.0, top]), v_d, np.zeros(3)))   # the drone, not spinning
    after = bodies(x1, [(both.mass, np.asarray(both.com), np.asarray(both.inertia))])
    p0 = sum(m * v for m, _, v, _ in before)
    p1 = sum(m * v for m, _, v, _ in after)
    assert np.allclose(p0, p1, atol=1e-12)
    ref = np.zeros(3)                                 # angular momentum about the world origin
    L0 = sum(np.cross(r - ref, m * v) + h for m, r, v, h in before)
    L1 = sum(np.cross(r - ref, m * v) + h for m, r, v, h in after)
    assert np.allclose(L0, L1, atol=1e-10)
    assert np.allclose(x1[:6], x[:6])                 # positions do not jump
