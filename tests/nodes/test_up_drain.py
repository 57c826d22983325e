"""When `up` stops the graph after the source is done: once the consumers' diagnostics say
they hold its last block and every report, not after a fixed wait."""

from planetary_ros.msgs import topics
from planetary_ros.nodes.up import ANALYSER, RECORDER, drained

SRC = "/rig/rig_simulator"
ANA = "/rig/spectrum_analyser"
REC = "/bag_recorder"
BOTH = {ANALYSER, RECORDER}


def _diag(ana_last: int, reports: int, rec_last: int, rec_reports: int) -> dict:
    return {
        SRC: {"last_sequence": "59"},
        ANA: {"last_sequence": str(ana_last), "reports": str(reports)},
        REC: {
            f"last {topics.SIGNALS.name}": str(rec_last),
            f"received {topics.TUNING_REPORT.name}": str(rec_reports),
        },
    }


def test_the_graph_drains_when_every_consumer_holds_the_last_block_and_report():
    assert drained(_diag(59, 20, 59, 20), "rig_simulator", BOTH, view_reports=20)


def test_a_consumer_behind_holds_the_stop():
    src = "rig_simulator"
    assert not drained(_diag(40, 11, 59, 11), src, BOTH, 11)  # analyser behind
    assert not drained(_diag(59, 20, 55, 20), src, BOTH, 20)  # recorder behind on blocks
    assert not drained(_diag(59, 20, 59, 19), src, BOTH, 20)  # last report not recorded
    assert not drained(_diag(59, 20, 59, 20), src, BOTH, 19)  # nor seen by the view
    # Nothing heard from a consumer yet: not drained either.
    assert not drained({SRC: {"last_sequence": "59"}}, src, BOTH, 0)


def test_the_recorder_holds_the_stop_until_every_numbered_topic_has_the_last_block():
    diag = _diag(59, 20, 59, 20)
    rec = diag[REC]
    rec |= {f"last {topics.ENCODERS.name}": "58", f"received {topics.ENCODERS.name}": "59"}
    assert not drained(diag, "rig_simulator", BOTH, 20)  # its last encoder block is on the way
    rec[f"last {topics.ENCODERS.name}"] = "59"
    assert drained(diag, "rig_simulator", BOTH, 20)
    # A topic the source does not send (no tacho: no encoders) is not waited for.
    rec |= {f"last {topics.ENCODERS.name}": "-1", f"received {topics.ENCODERS.name}": "0"}
    assert drained(diag, "rig_simulator", BOTH, 20)


def test_only_the_consumers_still_running_are_waited_for():
    diag = _diag(40, 11, 59, 20)
    assert not drained(diag, "rig_simulator", BOTH, 20)
    assert drained(diag, "rig_simulator", {RECORDER}, 20)  # the analyser is gone
    assert drained(diag, "rig_simulator", set(), 0)
