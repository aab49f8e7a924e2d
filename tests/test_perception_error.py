"""The real-perception error model (issue 14): statistics of the perturbation against the model's parameters,
determinism, no mutation, validation, and the shipped fit. No real data needed."""
import copy
import math
from types import SimpleNamespace

import numpy as np
import pytest

from wheelchair_vs.sim.perception_error import (DROPOUT_STATUS, STRESS_PATH, ErrorModel, RealErrorPerception,
                                                load_error_model)

X0, T0, Y0 = 0.05, -0.1, 0.01


def _result(valid=True):
    f = SimpleNamespace(x_f=X0, y_f=Y0, theta_m=T0, rho_m=X0 * math.cos(T0) + Y0 * math.sin(T0), confidence=0.9,
                        valid=valid, valid_vp=valid, valid_left=valid, valid_right=valid)
    return SimpleNamespace(features=f, status="ok" if valid else "no_vanishing_point", timings_ms={"total": 3.0})


def _const(valid=True):
    return lambda image, t: _result(valid)


def _run(model, n, seed=3, fps=15.0, valid=True):
    p = RealErrorPerception(_const(valid), model, seed=seed, fps=fps)
    return [p(None, k / fps) for k in range(n)]


def _lag1(e):
    e = np.asarray(e) - np.mean(e)
    return float(np.sum(e[1:] * e[:-1]) / np.sum(e * e))


JITTER = ErrorModel(x_f_bias=0.004, x_f_sigma=0.02, x_f_ar=0.8, theta_m_bias=-0.003, theta_m_sigma=0.01,
                    theta_m_ar=0.5)


def test_bias_std_and_autocorrelation_match_the_model():
    n = 20000
    out = _run(JITTER, n)
    ex = np.array([r.features.x_f for r in out]) - X0
    et = np.array([r.features.theta_m for r in out]) - T0
    # AR(1): the standard error of the mean is sigma sqrt((1 + a) / ((1 - a) n)).
    se_x = 0.02 * math.sqrt(1.8 / 0.2 / n)
    se_t = 0.01 * math.sqrt(1.5 / 0.5 / n)
    assert abs(ex.mean() - 0.004) < 4 * se_x
    assert abs(et.mean() + 0.003) < 4 * se_t
    assert ex.std() == pytest.approx(0.02, rel=0.05)
    assert et.std() == pytest.approx(0.01, rel=0.04)
    assert _lag1(ex) == pytest.approx(0.8, abs=0.02)
    assert _lag1(et) == pytest.approx(0.5, abs=0.03)
    # rho_m follows eq (4), all valid, status unchanged.
    f = out[100].features
    assert f.rho_m == pytest.approx(f.x_f * math.cos(f.theta_m) + f.y_f * math.sin(f.theta_m))
    assert all(r.features.valid and r.status == "ok" for r in out)


def test_same_correlation_time_at_another_frame_rate():
    m = ErrorModel(x_f_sigma=0.02, x_f_ar=0.8, fps=15.0)
    out = _run(m, 20000, fps=30.0)
    ex = np.array([r.features.x_f for r in out]) - X0
    assert _lag1(ex) == pytest.approx(0.8 ** 0.5, abs=0.015)
    assert m.at_fps(30.0).correlation_time_s() == pytest.approx(m.correlation_time_s())


def test_dropout_rate():
    n, p = 20000, 0.07
    out = _run(ErrorModel(dropout_prob=p), n)
    drop = np.array([not r.features.valid for r in out])
    assert abs(drop.mean() - p) < 4 * math.sqrt(p * (1 - p) / n)
    for r in out:
        if not r.features.valid:
            assert r.status == DROPOUT_STATUS and not r.features.valid_vp and r.features.confidence == 0.0
            assert math.isfinite(r.features.x_f) and math.isfinite(r.features.theta_m)
        else:
            assert r.status == "ok"


def test_dropouts_in_bursts_have_the_run_length_and_the_long_run_fraction():
    """dropout_burst_frames L: a dropout, once started (probability dropout_prob outside one), lasts L frames;
    the fraction of frames dropped is p L / (p L + 1 - p) (ErrorModel.dropout_fraction), and at twice the frame
    rate a dropout lasts as long in seconds."""
    n, p, L = 30000, 0.03, 5
    m = ErrorModel(dropout_prob=p, dropout_burst_frames=L)
    drop = np.array([not r.features.valid for r in _run(m, n)])
    edges = np.diff(np.r_[0, drop.astype(int), 0])
    runs = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
    # back-to-back dropouts join into one run of a multiple of L frames
    assert np.all(runs % L == 0) and np.mean(runs == L) > 0.8
    f = m.dropout_fraction()
    assert f == pytest.approx(p * L / (p * L + 1 - p))
    assert abs(drop.mean() - f) < 0.02
    m30 = m.at_fps(30.0)
    assert m30.dropout_burst_frames == 2 * L
    assert m30.dropout_fraction() == pytest.approx(f, rel=0.05)
    assert ErrorModel(dropout_prob=p).at_fps(30.0).dropout_prob == p   # one-frame dropouts stay per frame


def test_the_stress_model_is_the_first_fit_and_real_the_current_one():
    """"stress" (perception_error_stress.yaml) keeps the first fit's wrong readings, 30-58° off (x_f off by
    0.5-1.4); "real" (perception_error.yaml) is the fit on the current pipeline, whose wrong readings are small
    and whose dropouts come in runs."""
    stress, real = load_error_model("stress"), load_error_model("real")
    assert stress.wrong_x_f_min > 0.5 and stress.wrong_fraction() > 0.1
    assert real.wrong_x_f_max < stress.wrong_x_f_min and real.dropout_burst_frames > 1
    assert real == ErrorModel.load() and stress == ErrorModel.load(STRESS_PATH)


def test_an_unknown_model_name_is_an_error_that_lists_the_shipped_names(tmp_path):
    with pytest.raises(ValueError, match=r"'bogus' is not one of: none, real, stress, nor a YAML file"):
        load_error_model("bogus")
    path = tmp_path / "m.yaml"
    path.write_text("model:\n  x_f_sigma: 0.01\n")
    assert load_error_model(str(path)) == ErrorModel(x_f_sigma=0.01)


def test_wrong_reading_rate_bursts_and_size():
    m = ErrorModel(wrong_rate=0.01, wrong_burst_frames=6, wrong_x_f_min=0.3, wrong_x_f_max=0.6,
                   wrong_theta_m_min=0.1, wrong_theta_m_max=0.2)
    n = 60000
    out = _run(m, n)
    ex = np.array([r.features.x_f for r in out]) - X0
    et = np.array([r.features.theta_m for r in out]) - T0
    wrong = np.abs(ex) > 1e-12
    assert all(r.features.valid and r.status == "ok" for r in out)  # the perception does not know
    # Fraction in bursts: p L / (p L + 1 - p); bursts are runs of exactly L frames (or several back to back).
    frac = m.wrong_fraction()
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, wrong.astype(int), 0])))[::2]
    n_bursts = runs.sum() / 6
    assert abs(wrong.mean() - frac) < 5 * math.sqrt(frac * (1 - frac) * 6 / n)
    assert np.all(runs % 6 == 0) and n_bursts > 50
    assert np.all((np.abs(ex[wrong]) >= 0.3) & (np.abs(ex[wrong]) <= 0.6))
    assert np.all((np.abs(et[wrong]) >= 0.1) & (np.abs(et[wrong]) <= 0.2))
    assert np.all(et[~wrong] == 0.0)
    assert 0.3 < np.mean(ex[wrong] > 0) < 0.7       # both signs
    # The offset is constant within a burst.
    starts = np.flatnonzero(np.diff(np.r_[0, wrong.astype(int)]) == 1)
    for s in starts[:20]:
        assert np.all(ex[s:s + 6] == ex[s])


def test_deterministic_per_seed():
    a = [(r.features.x_f, r.features.theta_m, r.features.valid) for r in _run(ErrorModel.load(), 500, seed=11)]
    b = [(r.features.x_f, r.features.theta_m, r.features.valid) for r in _run(ErrorModel.load(), 500, seed=11)]
    c = [(r.features.x_f, r.features.theta_m, r.features.valid) for r in _run(ErrorModel.load(), 500, seed=12)]
    assert a == b and a != c


def test_input_never_mutated_and_invalid_stays_invalid():
    src = _result(True)
    before = copy.deepcopy(vars(src.features)), src.status, dict(src.timings_ms)
    p = RealErrorPerception(lambda im, t: src, ErrorModel.load(), seed=1, fps=15.0)
    for k in range(300):
        r = p(None, k / 15.0)
        assert r is not src and r.features is not src.features
    assert (vars(src.features), src.status, src.timings_ms) == before
    bad = _result(False)
    bad.features.x_f = float("nan")
    p = RealErrorPerception(lambda im, t: bad, ErrorModel.load(), seed=1, fps=15.0)
    for k in range(300):
        r = p(None, k / 15.0)
        assert not r.features.valid and not r.features.valid_vp and r.status == "no_vanishing_point"
        assert math.isnan(r.features.x_f) and r.features.theta_m == T0


def test_outputs_finite_with_the_shipped_model():
    out = _run(ErrorModel.load(), 5000)
    for r in out:
        f = r.features
        assert all(math.isfinite(getattr(f, k)) for k in ("x_f", "y_f", "theta_m", "rho_m", "confidence"))


def test_none_is_the_identity():
    out = _run(ErrorModel.none(), 200)
    ref = _result(True)
    for r in out:
        assert vars(r.features) == vars(ref.features) and r.status == "ok" and r.timings_ms == {"total": 3.0}


def test_none_result_passes_through():
    p = RealErrorPerception(lambda im, t: None, ErrorModel.load(), seed=0, fps=15.0)
    assert p(None, 0.0) is None


@pytest.mark.parametrize("field,value", [
    ("x_f_sigma", -0.01), ("x_f_ar", 1.0), ("theta_m_ar", -0.1), ("dropout_prob", 1.5), ("wrong_rate", -1.0),
    ("wrong_burst_frames", 0), ("wrong_burst_frames", 2.5), ("dropout_burst_frames", 0), ("x_f_bias", float("nan")), ("fps", 0.0),
    ("theta_m_sigma", "big"), ("wrong_x_f_max", -0.1),
])
def test_bad_parameters_raise_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field) as exc:
        ErrorModel(**{field: value})
    assert repr(value) in str(exc.value) or str(value) in str(exc.value)


def test_unknown_key_in_yaml_raises(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text("model:\n  x_f_sigma: 0.01\n  x_f_jitter: 0.02\n")
    with pytest.raises(ValueError, match="x_f_jitter"):
        ErrorModel.load(p)
    p.write_text("model:\n  x_f_sigma: 0.01\n  dropout_prob: 2\n")
    with pytest.raises(ValueError, match="dropout_prob"):
        ErrorModel.load(p)


def test_shipped_fit_loads_and_is_plausible():
    m = ErrorModel.load()
    assert 0.01 <= m.x_f_sigma <= 0.03            # about 1 deg on real photographs (issue 14)
    assert abs(m.x_f_bias) < 0.01
    assert 0.0 <= m.x_f_ar < 0.99 and 0.0 <= m.theta_m_ar < 0.99
    assert 0.003 <= m.theta_m_sigma <= 0.1
    assert 0.0 <= m.dropout_prob < 0.2
    # wrong = more than 5° off in direction; its x_f part may be less (the rest vertical): tan 5° = 0.0875
    assert 0.0 < m.wrong_fraction() < 0.3 and 0.0 < m.wrong_x_f_min <= m.wrong_x_f_max < 2.0
    assert 1 <= m.dropout_burst_frames <= 8 and 0.0 < m.dropout_fraction() < 0.3
    assert m.fps == 15.0
