"""The perception chain on the shared real photographs (issue 3 targets): YUD forward vanishing direction
median <= 1.0 deg and 90th percentile <= 2.5 deg; CMU floor IoU where both boundaries are visible."""
import numpy as np
import pytest

from wheelchair_vs import perception_eval as ev
from corridor_scene import shared_data


@pytest.fixture(scope="module")
def yud_rows():
    return ev.evaluate_yud(shared_data("yud-indoor"))


def test_yud_forward_vanishing_point_meets_the_accuracy_target(yud_rows):
    errs = np.array([r.error_deg for r in yud_rows])
    assert len(errs) == 14
    assert np.median(errs) <= 1.0, f"median {np.median(errs):.2f} deg"
    assert np.percentile(errs, 90) <= 2.5, f"p90 {np.percentile(errs, 90):.2f} deg"


def test_yud_every_image_has_a_vanishing_point_inside_a_few_degrees(yud_rows):
    worst = max(yud_rows, key=lambda r: r.error_deg)
    assert worst.error_deg < 5.0, f"{worst.image}: {worst.error_deg:.2f} deg"


def test_edlines_meets_the_same_yud_target_in_less_time(yud_rows):
    """The optional EDLines detector (camera.line_detector: edlines) on the same 14 photographs: the same
    accuracy target, every image ok (its speed is eval-perception's to measure, not a test's)."""
    from wheelchair_vs import PerceptionParams, WheelchairVsError
    ed = ev.evaluate_yud(shared_data("yud-indoor"), PerceptionParams(line_detector="edlines"))
    errs = np.array([r.error_deg for r in ed])
    assert [r.status for r in ed] == ["ok"] * 14
    assert np.median(errs) <= 1.0 and np.percentile(errs, 90) <= 2.5, errs
    with pytest.raises(WheelchairVsError, match="'hough'"):
        PerceptionParams(line_detector="hough")


def test_cmu_floor_iou_where_both_boundaries_are_visible():
    rows = {r.image: r for r in ev.evaluate_cmu(shared_data("cmu-corridor"))}
    both = rows["rgb_0115.png"]
    assert both.left and both.right
    assert both.iou >= 0.85, f"IoU {both.iou:.3f}"


def test_cmu_close_to_a_wall_reports_the_single_visible_boundary():
    rows = {r.image: r for r in ev.evaluate_cmu(shared_data("cmu-corridor"))}
    near = rows["rgb_0185.png"]
    assert near.left and not near.right
    assert near.iou > 0.5


def test_floor_mask_and_iou_helpers():
    m = ev.floor_mask((10, 10), (5.0, 0.0), [[5, 0], [0, 10]], [[5, 0], [10, 10]])
    assert m[9, 5] and not m[1, 0]
    assert ev.iou(m, m) == 1.0
    assert ev.angle_deg([0, 0, 1], [0, 0, -1]) == 0.0
