"""User models: repeatable by seed, and each impairment does what its name says."""
import math

import numpy as np
import pytest

from wheelchair_vs.sim import USER_MODELS, Observation, make_user


def _hands(name, seed, n=600, dt=1 / 60, lateral=0.1, heading=0.05):
    u = make_user(name, seed)
    return np.array([u.hand(Observation(k * dt, lateral, heading)) for k in range(n)])


@pytest.mark.parametrize("name", list(USER_MODELS))
def test_same_seed_same_user_other_seed_other_user(name):
    a, b = _hands(name, 11), _hands(name, 11)
    assert np.array_equal(a, b)
    if name != "ideal":  # the ideal user has no randomness
        c = _hands(name, 12)
        assert not np.array_equal(a, c)


def test_ideal_user_steers_back_toward_the_centre():
    u = make_user("ideal", 0, reaction_s=0.0)
    # left of the centre line and aligned: turn right (p_y > 0)
    assert u.hand(Observation(0.0, 0.4, 0.0))[1] > 0
    u = make_user("ideal", 0, reaction_s=0.0)
    assert u.hand(Observation(0.0, -0.4, 0.0))[1] < 0


def test_reaction_delay_holds_the_old_view():
    u = make_user("ideal", 0, reaction_s=0.5)
    first = u.hand(Observation(0.0, 0.0, 0.0))[1]
    # the chair is suddenly far left, but the user still acts on what it saw 0.5 s ago
    assert u.hand(Observation(0.3, 0.6, 0.0))[1] == pytest.approx(first)
    assert u.hand(Observation(0.8, 0.6, 0.0))[1] > first  # now it sees the t = 0.3 view


def test_tremor_oscillates_between_4_and_6_hz():
    for seed in range(5):
        u = make_user("tremor", seed)
        t = np.arange(0, 10, 1 / 200)
        d = np.array([u.disturbance(x)[1] for x in t])
        spec = np.abs(np.fft.rfft(d))
        f = np.fft.rfftfreq(t.size, 1 / 200)[np.argmax(spec)]
        assert 4.0 <= f <= 6.0


def test_jerks_are_poisson_impulses_of_both_signs():
    u = make_user("jerky", 3, horizon_s=2000.0)
    starts = np.array([j[0] for j in u.jerks])
    rate = len(starts) / 2000.0
    # intervals: exponential gaps plus the jerk durations (mean 0.65 s)
    assert rate == pytest.approx(1.0 / (1.0 / u.rate_hz + 0.65), rel=0.15)
    signs = np.sign([j[2] for j in u.jerks])
    assert (signs > 0).any() and (signs < 0).any()
    s, dur, amp = u.jerks[0]
    assert u.disturbance(s + dur / 2)[1] == pytest.approx(amp)
    assert u.disturbance(s - 1e-3) == (0.0, 0.0)


def test_drifting_user_biases_the_heading_slowly():
    u = make_user("drifting", 5)
    b = np.array([u.heading_bias(t) for t in np.arange(0, 60, 0.5)])
    assert 0.1 < np.abs(b).max() <= 0.25
    assert np.abs(np.diff(b)).max() < 0.1  # slow: under 0.1 rad per 0.5 s


def test_inattentive_user_ignores_small_offsets():
    u = make_user("inattentive", 2)
    assert u.lateral_error(0.9 * u.deadzone_m) == 0.0
    assert u.lateral_error(u.deadzone_m + 0.1) == pytest.approx(0.1)
    assert u.reaction_s >= 1.0


def test_unknown_user_model_is_rejected():
    with pytest.raises(ValueError, match="user model"):
        make_user("reckless", 0)
