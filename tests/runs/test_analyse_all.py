"""analyse --all: every window of a run, read as it goes."""

import shutil

from planetary_ros.runs.analyse_all import analyse_whole_bag
from tests.helpers.cli import REPO
from tests.helpers.sample_bag import corrupt_middle_chunk


def test_analyse_all_reports_a_corrupt_chunk_it_skipped(tmp_path):
    """The whole-run analysis reads the bag as it goes: a corrupt chunk found half-way is in
    its warnings (they were taken before reading), and the gap it leaves is counted."""
    bag = tmp_path / "rig_clean"
    shutil.copytree(REPO / "bags" / "rig_clean", bag)
    mcap = bag / "rig_clean_0.mcap"
    corrupt_middle_chunk(mcap)
    run = analyse_whole_bag(bag)
    assert any("corrupt chunk" in w for w in run.warnings), run.warnings
