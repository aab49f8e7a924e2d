"""fit-perception-error's model from measured statistics (commands/fit_perception_error.model_from): the runs of
frames without valid features give the dropout length, frame-weighted (a photograph refused in all its frames
and one-frame flicker cannot share one length; the long one is the pessimistic one), and the start probability
gives back the measured fraction. No real data needed: the statistics are given."""
from types import SimpleNamespace

import pytest

from wheelchair_vs.commands.fit_perception_error import model_from
from wheelchair_vs.sim.perception_error import ErrorModel


def _stats(dropout_runs, frames):
    dropped = sum(dropout_runs)
    return {"bias": 0.001, "sigma": 0.013, "ar": 0.89, "dropout_prob": dropped / frames,
            "dropout_runs": dropout_runs, "outlier_fraction": 6 / 111, "runs": [4, 2],
            "outlier_abs_x_f": [0.0616, 0.08, 0.1114]}


def test_dropout_runs_give_a_frame_weighted_length_and_the_measured_fraction():
    runs = [8, 1, 3, 2, 1, 1, 1]  # the current pipeline's fit half: one refused photograph and flicker
    sx = _stats(runs, 128)
    res = {"x_fit": sx, "x_all": sx, "theta": {"rms": 0.014, "ar": 0.48}}
    d = model_from(res, SimpleNamespace(fps=15.0))
    assert d["dropout_burst_frames"] == round(sum(r * r for r in runs) / sum(runs)) == 5  # plain mean 2.4
    m = ErrorModel.from_dict(d)
    assert m.dropout_fraction() == pytest.approx(17 / 128, rel=1e-3)
    assert m.wrong_burst_frames == 3 and m.wrong_fraction() == pytest.approx(6 / 111, rel=1e-3)


def test_no_dropouts_give_none():
    sx = _stats([], 128)
    d = model_from({"x_fit": sx, "x_all": sx, "theta": {"rms": 0.014, "ar": 0.48}}, SimpleNamespace(fps=15.0))
    assert d["dropout_prob"] == 0.0 and d["dropout_burst_frames"] == 1
    assert ErrorModel.from_dict(d).dropout_fraction() == 0.0
