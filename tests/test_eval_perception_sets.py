"""`wheelchair-vs eval-perception --data DIR` on sets it was never told about: any folder of DIR with a
ground_truth.json is a set, evaluated by what it labels (the forward direction, or the floor), and reported as
held-out. The sets here are made of the shared photographs (symbolic links, nothing copied) with their labels
thinned to the least a new set needs: the direction, no forward_in_frame, no forward_vp_px."""
from __future__ import annotations

import json

import numpy as np
import pytest

from wheelchair_vs import perception_eval as ev
from wheelchair_vs.cli import main
from shared_data import shared_data


@pytest.fixture(scope="module")
def unseen(tmp_path_factory):
    """DIR with: `corridors/` (every 6th yud-more photograph, labelled with the direction only), `floors/`
    (the CMU frames and masks under another name) and `broken/` (a ground_truth.json that labels nothing)."""
    root = tmp_path_factory.mktemp("unseen_data")
    more, cmu = shared_data("yud-more"), shared_data("cmu-corridor")
    doc = json.loads((more / "ground_truth.json").read_text())
    picked = sorted(doc["images"], key=lambda i: i["image"])[::6]
    (root / "corridors").mkdir()
    for item in picked:
        (root / "corridors" / item["image"]).symlink_to(more / item["image"])
    thin = [{"image": i["image"], "forward_direction_camera": i["forward_direction_camera"]} for i in picked]
    (root / "corridors" / "ground_truth.json").write_text(json.dumps({"camera": doc["camera"], "images": thin}))
    cdoc = json.loads((cmu / "ground_truth.json").read_text())
    (root / "floors").mkdir()
    for item in cdoc["images"]:
        for key in ("image", "floor_mask"):
            (root / "floors" / item[key]).symlink_to(cmu / item[key])
    (root / "floors" / "ground_truth.json").write_text(json.dumps({"camera": cdoc["camera"], "images": cdoc["images"]}))
    (root / "broken").mkdir()
    (root / "broken" / "ground_truth.json").write_text(json.dumps({"camera": doc["camera"],
                                                                   "images": [{"image": "P1020819.jpg"}]}))
    return root, picked


def _run(capsys, *argv):
    rc = main(["eval-perception", *map(str, argv)])
    out, err = capsys.readouterr()
    return rc, out, err


def test_every_labelled_folder_is_a_set_reported_as_held_out_with_what_its_labels_allow(unseen, capsys):
    root, picked = unseen
    rc, out, err = _run(capsys, "--data", root, "--no-peer", "--no-synthetic", "--json")
    assert rc == 0, err
    assert "skipped" in err and "broken" in err and "forward_direction_camera" in err  # named, not silently lost
    doc = json.loads(out)
    assert set(doc["sets"]) == {"corridors", "floors"}
    rows = {r["image"]: r for r in doc["sets"]["corridors"]["images"]}
    assert sorted(rows) == [i["image"] for i in picked]
    # Without forward_in_frame and forward_vp_px, both come from the direction and the intrinsics, as the
    # full labels have them.
    for item in picked:
        r = rows[item["image"]]
        assert r["in_frame"] == item["forward_in_frame"], item["image"]
        assert r["half"] == "held-out"
        if item["forward_in_frame"]:
            assert np.allclose(r["truth_px"], item["forward_vp_px"], atol=0.01), item["image"]
    # The same photographs, the same pipeline: the same answers as in yud-more itself.
    known = {r.image: r for r in ev.evaluate_yud(shared_data("yud-more"), halves=True)}
    for name, r in rows.items():
        assert r["status"] == known[name].status and r["error_deg"] == pytest.approx(known[name].error_deg, abs=1e-6)
    n_in = sum(i["forward_in_frame"] for i in picked)
    assert doc["sets"]["corridors"]["in_frame"]["images"] == n_in
    assert doc["sets"]["corridors"]["out_of_frame"]["images"] == len(picked) - n_in
    assert doc["in_frame_every_set"]["images"] == n_in
    ious = {r["image"]: r["iou"] for r in doc["sets"]["floors"]["images"]}
    ref = {r.image: r.iou for r in ev.evaluate_cmu(shared_data("cmu-corridor"))}
    assert ious == pytest.approx(ref)


def test_the_text_report_has_a_section_per_set_and_one_set_can_be_given_alone(unseen, capsys):
    root, picked = unseen
    rc, out, err = _run(capsys, "--data", root, "--no-peer", "--no-synthetic")
    assert rc == 0, err
    assert "corridors (not tuned on), forward in frame" in out
    assert "corridors (not tuned on), forward OUT of frame" in out
    assert "floors (floor set, not tuned on) (2 images)" in out and "min IoU" in out
    rc, out, err = _run(capsys, "--data", root / "corridors", "--no-peer", "--no-synthetic")
    assert rc == 0, err
    assert "corridors (not tuned on), forward in frame" in out and "floors" not in out
    assert f"({len(picked)} photographs of the vanishing-point sets, ours)" in out


def test_a_folder_without_any_set_is_refused_naming_it(tmp_path, capsys):
    rc, out, err = _run(capsys, "--data", tmp_path, "--no-peer", "--no-synthetic")
    assert rc != 0
    assert f"no set with a ground_truth.json under {tmp_path}" in err
