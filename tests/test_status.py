"""The status in words (status.py): every reason the supervisor can give is explained, the most actionable
first, and run's status line prints a change once on a pipe and counts the ticks for the summary."""
import io
import re
from pathlib import Path

from wheelchair_vs.status import REASONS, STATES, StatusLine, explain

ROOT = Path(__file__).resolve().parents[1]


def test_every_reason_of_the_supervisor_has_words():
    src = (ROOT / "cpp" / "src" / "safety" / "safety_supervisor.cpp").read_text()
    block = src[src.index("reasons_string"):]
    names = set(re.findall(r'"([a-z_]+)"', block[:block.index("}\n") + 2000]))
    known = {name for name, _ in REASONS}
    assert names - known == set(), names - known


def test_the_most_actionable_reason_comes_first_and_unknown_ones_are_kept():
    text = explain("stopping", "neutral_stick,stale_frame,something_new")
    assert text.startswith("stopping: camera stale")
    assert text.index("camera stale") < text.index("stick is neutral") and "something_new" in text
    assert explain("waiting_for_neutral", "not_armed") == \
        "not armed: waiting for a neutral stick (release the joystick to centre, then drive)"
    assert explain("active", "") == STATES["active"]


def test_the_status_line_prints_changes_once_on_a_pipe_and_summarizes():
    out = io.StringIO()
    line = StatusLine(out)
    for k in range(6):
        line.update(k * 0.1, "waiting_for_neutral", "not_armed", 0.0, 0.0, k)
    for k in range(2):
        line.update(1 + k * 0.1, "active", "", 0.3, 0.0, 6 + k)
    lines = out.getvalue().splitlines()
    assert lines == ["run: not armed: waiting for a neutral stick (release the joystick to centre, then drive)",
                     "run: assisting"]
    assert line.summary().startswith("75 % not armed")


def test_the_overlay_shows_the_numbers_the_loop_used_and_a_legend(tmp_path):
    """Pipeline.overlay with the loop's extras draws the panel and the legend (pixels change where they go) and
    the weights the supervisor used colour the feature (blue when h > 0)."""
    import numpy as np

    from wheelchair_vs import Camera, Pipeline
    from wheelchair_vs.config import default_control_params
    from wheelchair_vs.status import overlay_extras

    from corridor_scene import shared_data
    import cv2

    data = shared_data("yud-indoor")
    img = cv2.imread(str(sorted(data.glob("*.jpg"))[0]))
    pipe = Pipeline(Camera.from_file(str(data / "ground_truth.json")), default_control_params())
    res = pipe.perceive(img, 0.0)
    record = {"u": 0.31, "omega": -0.12, "u_op": 0.4, "omega_op": 0.0, "f_x": 0.0, "f_y": 1.5, "h_xf": 0.7,
              "h_thetam": 0.0, "safety_state": "active", "safety_reasons": ""}
    extras = overlay_extras(record)
    assert extras["lines"][0].startswith("u +0.31 m/s  w -0.12 rad/s") and "force (+0.00, +1.50) N" in extras["lines"]
    assert extras["lines"][2] == "assisting"
    plain = pipe.overlay(img, res)
    with_extras = pipe.overlay(img, res, **extras)
    assert plain.shape == img.shape and with_extras.shape == img.shape
    # the panel grows by the three lines: rows 50-90 at the left differ
    assert np.abs(with_extras[50:90, :200].astype(int) - plain[50:90, :200].astype(int)).sum() > 0
    # h_xf = 0.7 draws the vanishing point cross blue (B channel high, G low) where it was green
    if res.features.valid_vp:
        u, v = int(round(res.features.vp_px[0])), int(round(res.features.vp_px[1]))
        patch = with_extras[max(0, v - 1):v + 2, max(0, u - 8):u + 9].reshape(-1, 3).astype(int)
        assert (patch[:, 0] - patch[:, 1]).max() > 100


def test_every_commands_help_is_plain_text_without_rst_marks():
    """The help a user reads (issue 11): no reStructuredText literal marks, paragraphs kept."""
    from wheelchair_vs.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name, p in sub.choices.items():
        text = p.format_help()
        assert "``" not in text, name
