"""``wheelchair-vs bench`` on the real stills: the repeats of each photograph run with tracking on (they were
all detected, 0 of 64 tracked, while the section reported on tracking), and its JSON holds the figures it prints."""
import json

from wheelchair_vs.cli import main
from shared_data import DATA, shared_data


def test_bench_stills_track_the_repeats_of_the_photographs(capsys):
    shared_data("yud-indoor")
    assert main(["bench", "--data", str(DATA), "--frames", "0", "--repeat", "3", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    st = doc["stills"]
    assert st["repeats"] == 2 * 16
    assert st["repeats_tracked"] >= 8, st["repeats_tracked"]
    assert "tracked" in st["stages"] and "track" in st["stages"]["tracked"]
    assert st["stages"]["detected"]["lsd"]["median_ms"] > 0
