"""``wheelchair-vs demo`` and ``evaluate`` (short versions) run and write metrics.json in the issue's format."""
import json

import numpy as np

from wheelchair_vs.cli import main

REQUIRED = ("runs", "collisions", "min_clearance_m", "authority", "mean_abs_du", "mean_abs_domega",
            "mean_correction", "peak_force_n")


def _strict(text):
    """Parse as strict JSON: NaN / Infinity are not JSON."""
    def reject(name):
        raise ValueError(f"metrics.json holds {name}, which is not JSON")
    return json.loads(text, parse_constant=reject)


def _check_modes(doc):
    assert set(doc["modes"]) == {"manual", "assist", "assist_haptic"}
    for mode, m in doc["modes"].items():
        for key in REQUIRED:
            assert key in m, (mode, key)
        assert isinstance(m["runs"], int) and isinstance(m["collisions"], int)
        assert 0 <= m["collisions"] <= m["runs"]
        assert 0.0 <= m["authority"] <= 1.0


def test_the_default_demo_scenario_is_one_where_the_manual_driver_hits_the_wall_and_assistance_prevents_it():
    """The main job's scenario (drifting user, 1.2 m, seed 3), with ground-truth features for speed; the
    real-perception figures are in docs/simulator.md."""
    from wheelchair_vs.sim import Scenario, make_world, run, run_metrics

    sc = Scenario(user="drifting", width_m=1.2, length_m=20.0, seed=3, perception="oracle")
    world = make_world(sc)
    m = {mode: run_metrics(run(sc, mode, world=world)) for mode in ("manual", "assist", "assist_haptic")}
    assert m["manual"]["collision"]
    assert not m["assist"]["collision"] and not m["assist_haptic"]["collision"]
    assert m["assist_haptic"]["mean_correction"] < 0.8 * m["assist"]["mean_correction"]


def test_demo_writes_report_video_and_metrics(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--length", "5", "--fps", "10", "--quiet"]) == 0
    doc = _strict((out / "metrics.json").read_text())
    _check_modes(doc)
    assert doc["scenario"]["user"] == "drifting" and doc["scenario"]["width_m"] == 1.2
    assert doc["modes"]["manual"]["mean_abs_du"] == 0.0
    for name in ("report.md", "demo.mp4", "map.png", "fig_xf.png", "fig_theta_m.png", "fig_velocities.png",
                 "fig_forces.png", "fig_corrections.png", "log_manual.csv"):
        assert (out / name).stat().st_size > 0, name
    printed = capsys.readouterr().out
    assert "assist_haptic" in printed and "collisions" in printed
    assert "perception: **pipeline**, line tracking on;" in (out / "report.md").read_text()  # the chair's default
    # one log schema: the demo's logs are the chair's frame log (frame_log.COLUMNS first), readable by `plot`
    from wheelchair_vs.frame_log import COLUMNS, read_log

    log = read_log(out / "log_assist.csv")
    header = (out / "log_assist.csv").read_text().splitlines()[0].split(",")
    assert header[:len(COLUMNS)] == COLUMNS and len(set(header)) == len(header)
    assert len(log["t"]) > 10 and {"clearance", "x_f_gt", "x", "y"} <= set(log)
    assert set(log["safety_state"]) <= {"waiting_for_neutral", "active", "degraded", "stopping"}
    assert main(["plot", str(out / "log_assist.csv"), "--out", str(tmp_path / "fig")]) == 0
    # every chair column is filled, as in the chair's own log (ChairLoop's record of each frame)
    ok = log["status"] == "ok"
    assert ok.sum() > 10
    for c in ("stamp", "frame", "vp_u", "vp_v", "y_f", "rho_m", "frame_rival", "latency_ms", "joystick_age_s"):
        assert np.isfinite(log[c][ok]).all(), c
    assert (log["valid_vp"][ok] == 1).all() and set(log["gate"]) <= {"ok", "stop"}
    assert np.all(np.diff(log["frame"]) >= 0) and log["frame"][-1] == len(log["t"])
    tracked = np.isfinite(log["ms_track"]) & np.isnan(log["ms_lsd"])
    assert tracked.sum() > 5  # the tracked frames' stage time (line tracking is the default)
    manual = read_log(out / "log_manual.csv")  # the loop drives nothing there: no supervisor columns
    assert set(manual["gate"]) == {""} and set(manual["safety_state"]) == {""}
    assert np.isfinite(manual["vp_u"][manual["status"] == "ok"]).all()


def test_evaluate_aggregates_runs_per_mode(tmp_path):
    out = tmp_path / "eval"
    assert main(["evaluate", "--runs", "3", "--seed", "5", "--out", str(out), "--oracle", "--length", "6",
                 "--users", "ideal,jerky", "--widths", "1.5,2.0", "--quiet"]) == 0
    doc = _strict((out / "metrics.json").read_text())
    _check_modes(doc)
    assert doc["modes"]["assist"]["runs"] == 3
    assert [r["user"] for r in doc["modes"]["manual"]["per_run"]] == ["ideal", "jerky", "ideal"]
    assert [r["width_m"] for r in doc["modes"]["manual"]["per_run"]] == [1.5, 1.5, 2.0]


def test_evaluate_runs_narrow_corridors_and_skips_only_one_the_chair_cannot_pass(tmp_path):
    out = tmp_path / "narrow"
    assert main(["evaluate", "--runs", "2", "--out", str(out), "--oracle", "--length", "5", "--users", "ideal",
                 "--widths", "1.0,0.7", "--quiet"]) == 0
    doc = _strict((out / "metrics.json").read_text())
    assert doc["modes"]["manual"]["runs"] == 1 and doc["modes"]["assist"]["per_run"][0]["width_m"] == 1.0
    assert doc["modes"]["assist"]["collisions"] == 0
    assert "the chair cannot pass" in doc["skipped"][0]["reason"] and doc["skipped"][0]["width_m"] == 0.7


def test_evaluate_runs_the_reach_law_and_field_overrides_and_records_them(tmp_path):
    out = tmp_path / "reach"
    assert main(["evaluate", "--runs", "2", "--seed", "9004", "--out", str(out), "--oracle", "--length", "14",
                 "--users", "jerky", "--widths", "1.0", "--law", "reach", "--set", "response_time=0.6",
                 "--quiet"]) == 0
    doc = _strict((out / "metrics.json").read_text())
    assert doc["law"] == "reach" and doc["overrides"] == {"response_time": 0.6}
    # seed 9004 (jerky, 1.0 m) collides with the paper's law even assisted (docs/simulator.md); not with reach
    assert doc["modes"]["assist"]["collisions"] == 0 and doc["modes"]["assist_haptic"]["collisions"] == 0
    paper = tmp_path / "paper"
    assert main(["evaluate", "--runs", "1", "--seed", "9004", "--out", str(paper), "--oracle", "--length", "14",
                 "--users", "jerky", "--widths", "1.0", "--law", "paper", "--quiet"]) == 0
    paper_doc = _strict((paper / "metrics.json").read_text())
    assert paper_doc["law"] == "paper" and paper_doc["modes"]["assist"]["collisions"] == 1
    # the product's default is the reach law
    default = tmp_path / "default"
    assert main(["evaluate", "--runs", "1", "--seed", "9004", "--out", str(default), "--oracle", "--length", "14",
                 "--users", "jerky", "--widths", "1.0", "--quiet"]) == 0
    assert _strict((default / "metrics.json").read_text())["law"] == "reach"


_CALLS = []


def _square(task):
    _CALLS.append(task["x"])
    return {"y": task["x"] ** 2}


def test_a_batch_resumes_from_its_finished_draws_and_reruns_a_changed_one(tmp_path):
    from wheelchair_vs.sim.batch import run_batch, task_key

    tasks = [{"x": i} for i in range(5)]
    assert [r["y"] for r in run_batch(_square, tasks, jobs=1, cache_dir=tmp_path)] == [0, 1, 4, 9, 16]
    assert _CALLS == [0, 1, 2, 3, 4]
    _CALLS.clear()
    (tmp_path / f"{task_key(tasks[0])}.json").write_text("{half written")  # interrupted while writing
    tasks[4] = {"x": 7}  # a changed draw is never taken for a finished one
    assert [r["y"] for r in run_batch(_square, tasks, jobs=1, cache_dir=tmp_path)] == [0, 1, 4, 9, 49]
    assert sorted(_CALLS) == [0, 7]  # the corrupt file's draw and the changed one, nothing else


def test_evaluate_with_two_jobs_gives_the_figures_of_one(tmp_path):
    args = ["evaluate", "--runs", "4", "--seed", "9001", "--oracle", "--length", "8", "--users", "drifting,jerky",
            "--widths", "1.0,1.2", "--quiet"]
    assert main(args + ["--jobs", "1", "--out", str(tmp_path / "one")]) == 0
    assert main(args + ["--jobs", "2", "--out", str(tmp_path / "two")]) == 0
    one, two = (_strict((tmp_path / d / "metrics.json").read_text()) for d in ("one", "two"))
    assert two["jobs"] == 2
    def figures(doc, mode):  # everything but the timings
        return [{k: v for k, v in r.items() if not k.startswith("ms_")} for r in doc["modes"][mode]["per_run"]]

    for mode in ("manual", "assist", "assist_haptic"):
        assert figures(one, mode) == figures(two, mode)
