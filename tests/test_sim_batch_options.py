"""The batch options of issue 14, each through a real run: the manual mode of a batch perceives nothing and says so,
the real-error perception option perturbs what the loop is given (the same way in both assisted modes), the block
shading keeps the perception's figures, and the product's defaults (reach law, alpha) reach the simulated chair."""
import json
import math

import numpy as np
import pytest

from wheelchair_vs.cli import main
from wheelchair_vs.config import CameraConfig, ControlConfig
from wheelchair_vs.sim import Scenario, make_control_params, run, run_metrics


def _short(**kw):
    return Scenario(user="drifting", width_m=1.2, length_m=6.0, seed=4, **kw)


def test_a_manual_batch_run_perceives_nothing_and_reports_no_perception_figures():
    log = run(_short(), "manual")
    assert log.perceived is False
    assert np.all(np.isnan(log["x_f"])) and np.all(log["valid"] == 0)
    m = run_metrics(log)
    assert math.isnan(m["xf_mae"]) and math.isnan(m["perception_valid"])
    # with a frame callback (the demo's video) the manual run perceives like the others
    seen = []
    log_v = run(_short(), "manual", frame_callback=lambda *a: seen.append(a[2] is not None))
    assert log_v.perceived and all(seen) and np.isfinite(log_v["x_f"]).any()
    # and the trajectory does not depend on it: the stick drives the chair
    n = min(len(log["x"]), len(log_v["x"]))
    np.testing.assert_allclose(log["x"][:n], log_v["x"][:n])
    np.testing.assert_allclose(log["y"][:n], log_v["y"][:n])


def test_the_real_error_option_perturbs_the_features_the_loop_is_given():
    clean = run(_short(perception="oracle"), "assist")
    noisy = run(_short(perception="oracle", perception_error="real"), "assist")
    err_clean = np.nanmean(np.abs(clean["x_f"] - clean["x_f_gt"]))
    err_noisy = np.nanmean(np.abs(noisy["x_f"] - noisy["x_f_gt"]))
    assert err_clean < 1e-9  # the oracle is the ground truth
    assert err_noisy > 0.005  # the fitted jitter alone is about 0.02 (sim/perception_error.yaml)
    # seeded by the draw: the same errors in a second run of the same scenario
    again = run(_short(perception="oracle", perception_error="real"), "assist")
    np.testing.assert_array_equal(noisy["x_f"], again["x_f"])


def test_a_bad_error_model_is_one_clear_error_before_any_draw(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("model:\n  x_f_sigma: -1\n")
    rc = main(["evaluate", "--runs", "1", "--oracle", "--out", str(tmp_path / "o"), "--perception-error", str(bad),
               "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and "x_f_sigma" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o" / "metrics.json").exists()


def test_block_shading_keeps_the_perception_figures_of_the_full_render():
    full = run_metrics(run(_short(render_step=1), "assist"))
    block = run_metrics(run(_short(render_step=2), "assist"))
    assert full["perception_valid"] > 0.9 and block["perception_valid"] > 0.9
    assert abs(full["xf_mae"] - block["xf_mae"]) < 0.01
    assert abs(full["theta_m_mae_rad"] - block["theta_m_mae_rad"]) < 0.01
    assert block["ms_render"] < full["ms_render"]


def test_the_tracking_option_reaches_the_perception_of_the_loop():
    """Scenario.tracking (evaluate --tracking on/off) is the chair YAML's camera.tracking: frames are tracked by
    default, every frame is detected with it off."""
    def tracked(sc):
        seen = []
        run(sc, "assist", frame_callback=lambda log, k, image, result, pipe, chair: seen.append(result.tracked))
        return seen
    on, off = tracked(_short()), tracked(_short(tracking=False))  # on: the default
    assert len(on) > 20 and sum(on) > len(on) // 2, f"{sum(on)} of {len(on)} tracked"
    assert not any(off)


def test_the_boundary_hold_option_reaches_the_perception_of_the_loop(monkeypatch):
    """Scenario.boundary_hold (evaluate --boundary-hold G) is the chair YAML's camera.boundary_hold: the loop's
    pipeline is built with that hysteresis gain; by default the chair's (3), 0 turns it off."""
    from wheelchair_vs.sim import closed_loop

    made = []
    real = closed_loop.make_perception_params

    def spy(*args, **kw):
        p = real(*args, **kw)
        made.append(p.boundary_hold_gain)
        return p

    monkeypatch.setattr(closed_loop, "make_perception_params", spy)
    run(Scenario(user="drifting", width_m=1.2, length_m=3.0, seed=4, boundary_hold=0.0), "assist")
    run(Scenario(user="drifting", width_m=1.2, length_m=3.0, seed=4), "assist")
    assert made == [0.0, 3.0]
    assert Scenario().boundary_hold == CameraConfig.boundary_hold == 3.0  # the simulated chair is the chair


def test_the_products_defaults_reach_the_simulated_chair():
    p = make_control_params(Scenario())
    assert str(p.law).lower().endswith(ControlConfig.law) and ControlConfig.law == "reach"
    assert p.alpha == pytest.approx(ControlConfig.alpha)
    paper = make_control_params(Scenario(control_overrides={"law": "paper"}))
    assert str(paper.law).lower().endswith("paper")


def test_evaluate_writes_a_summary_with_the_command_that_reproduces_it(tmp_path):
    out = tmp_path / "b"
    assert main(["evaluate", "--runs", "2", "--oracle", "--length", "6", "--widths", "1.2", "--users",
                 "drifting,low_vision", "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["command"].startswith("wheelchair-vs evaluate --runs 2 ") and "--law reach" in s["command"]
    assert set(s["by_user"]) == {"drifting", "low_vision"} and "per_run" not in s["modes"]["assist"]
    assert "corrective effort" in s["effort"]


def test_the_shipped_monte_carlo_summary_is_the_products_batch_over_every_user_model():
    """The table the demo's report shows in context is a real batch of the product: every user model, the
    product's law, real perception, no draw skipped, and the command that reproduces it."""
    from wheelchair_vs.sim import USER_MODELS
    from wheelchair_vs.sim.metrics import load_shipped_summary, summary_lines

    s = load_shipped_summary()
    assert s is not None, "sim/monte_carlo_summary.json is not shipped"
    assert s["perception"] == "pipeline" and s["law"] == ControlConfig.law and s["skipped"] == 0
    # the chair's own perception: its line tracking and boundary hysteresis defaults, no error model on top
    assert s["tracking"] is CameraConfig.tracking and s["boundary_hold"] == CameraConfig.boundary_hold
    assert s["perception_error"] == "none"
    assert set(s["by_user"]) == set(USER_MODELS) and s["runs"] >= 200
    assert s["command"].startswith("wheelchair-vs evaluate --runs ")
    lines = summary_lines(s)
    assert any(line.startswith("| **all** |") for line in lines) and any("Reproduce" in line for line in lines)


def test_the_fault_batch_passes_tracking_and_the_boundary_hold_to_every_run(monkeypatch):
    """evaluate --faults --tracking on --boundary-hold G measures that perception (before, both were silently
    dropped and the table was the defaults'); faults.json says which perception it measured."""
    from wheelchair_vs.sim import fault_eval

    seen = []

    def fake_run(sc, mode):
        seen.append((sc.tracking, sc.boundary_hold, sc.fault.name, mode))
        raise RuntimeError("stop here")  # the Scenario is what this test checks

    monkeypatch.setattr(fault_eval, "run", fake_run)
    task = {"fault": "dropped_frames", "seed": 3, "start_s": 3.0, "user": "tremor", "width_m": 1.8, "length_m": 7.0}
    for extra, want in (({"tracking": False, "boundary_hold": 0.0}, (False, 0.0)),
                        ({"tracking": True, "boundary_hold": 3.0}, (True, 3.0))):
        with pytest.raises(RuntimeError, match="stop here"):
            fault_eval.fault_run({**task, **extra})
        assert seen[-1] == (*want, "dropped_frames", "assist_haptic")

    tasks = []
    monkeypatch.setattr("wheelchair_vs.sim.batch.run_batch",
                        lambda fn, ts, **kw: tasks.extend(ts) or [_fake_fault_row() for _ in ts])
    doc = fault_eval.evaluate_faults(2, 5, ["tremor"], [1.8], names=["frozen_camera"], boundary_hold=0.0,
                                     tracking=True)
    assert [(t["boundary_hold"], t["tracking"]) for t in tasks] == [(0.0, True), (0.0, True)]
    assert doc["perception"] == {"tracking": True, "boundary_hold": 0.0}
    tasks.clear()
    doc = fault_eval.evaluate_faults(1, 5, ["tremor"], [1.8], names=["frozen_camera"])
    # the default perception is in the task too (its cache key): a batch of the old default is not resumed as new
    assert (tasks[0]["boundary_hold"], tasks[0]["tracking"]) == (3.0, True)
    assert doc["perception"] == {"tracking": True, "boundary_hold": 3.0}


def _fake_fault_row():
    return {"collision": False, "unsafe_motion_events": 0, "stop_latency_s": 0.3, "rule_stop_latency_s": 0.1,
            "reached_end": True, "min_clearance_m": 0.2}


@pytest.mark.parametrize("flag", [["--law", "paper"], ["--set", "gain_boost=1"], ["--perception-error", "real"],
                                  ["--oracle"]])
def test_the_fault_batch_refuses_the_options_it_would_silently_ignore(tmp_path, capsys, flag):
    rc = main(["evaluate", "--faults", "--runs", "1", "--out", str(tmp_path / "f"), "--quiet", *flag])
    err = capsys.readouterr().err
    assert rc == 2 and "--faults" in err and flag[0] in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "f" / "faults.json").exists()


def test_evaluate_over_ros_refuses_a_hold_the_node_would_not_get_and_takes_the_chairs_own(tmp_path, capsys,
                                                                                          monkeypatch):
    """--ros runs the real node on its chair YAML: --boundary-hold 0 would silently measure the default (3), so it
    is refused in one line; --boundary-hold 3 is the YAML's own and goes through."""
    from wheelchair_vs.ros import sil

    calls = []
    monkeypatch.setattr(sil, "evaluate_ros", lambda *a, **kw: calls.append(a))
    base = ["evaluate", "--ros", "--runs", "1", "--out", str(tmp_path / "r"), "--quiet"]
    assert main(base + ["--boundary-hold", "0"]) == 2
    err = capsys.readouterr().err
    assert "--boundary-hold" in err and len(err.strip().splitlines()) == 1 and not calls
    assert main(base + ["--boundary-hold", "3"]) == 0 and len(calls) == 1
    # The same for tracking: the node tracks by default (camera.tracking), so --tracking off is refused.
    assert main(base + ["--tracking", "off"]) == 2
    err = capsys.readouterr().err
    assert "--tracking" in err and len(err.strip().splitlines()) == 1 and len(calls) == 1
    assert main(base + ["--tracking", "on"]) == 0 and len(calls) == 2


@pytest.mark.parametrize("bad", ["-1", "nan", "101"])
def test_a_bad_boundary_hold_is_one_clear_error_before_any_draw(tmp_path, capsys, bad):
    """evaluate and evaluate --faults check --boundary-hold as eval-perception does (commands.boundary_hold_option):
    one line naming the option and the value, nothing written."""
    for extra in ([], ["--faults"]):
        rc = main(["evaluate", "--runs", "1", "--out", str(tmp_path / "o"), "--quiet", "--boundary-hold", bad, *extra])
        err = capsys.readouterr().err
        assert rc == 2 and f"--boundary-hold = {float(bad)}" in err and len(err.strip().splitlines()) == 1, err
        assert not (tmp_path / "o" / "metrics.json").exists() and not (tmp_path / "o" / "faults.json").exists()
