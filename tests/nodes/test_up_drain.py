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


def test_the_analyser_holds_the_stop_until_it_has_the_last_encoder_block():
    # The last window is completed by the last encoder block, which may come after the
    # signals' last: its report is not yet counted, and a recorder stopped now misses it.
    diag = _diag(59, 20, 59, 20)
    diag[ANA]["last_encoder_sequence"] = "58"
    assert not drained(diag, "rig_simulator", BOTH, 20)
    diag[ANA] |= {"last_encoder_sequence": "59", "reports": "21"}
    assert not drained(diag, "rig_simulator", BOTH, 21)  # the recorder has 20 of 21
    diag[REC][f"received {topics.TUNING_REPORT.name}"] = "21"
    assert drained(diag, "rig_simulator", BOTH, 21)
    # A source without encoders: none is waited for.
    diag[ANA]["last_encoder_sequence"] = "-1"
    assert drained(diag, "rig_simulator", BOTH, 21)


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


def test_the_end_summary_fits_80_columns():
    import io
    from pathlib import Path

    from planetary_rig_msgs.msg import StageVerdict, TuningReport

    from planetary_ros.bag.lost import TopicLoss
    from planetary_ros.nodes.up import UpResult, print_summary

    result = UpResult(3, Path("/tmp/runs/bench-run"), Path("/tmp/runs/bench-run.logs"))
    result.diagnostics = {
        SRC: {"blocks_published": "600", "real_time_factor": "1.000", "model_speed_factor": "5.42"},
        ANA: {"gaps": "0", "bad_blocks": "0"},
    }
    report = TuningReport(all_agree=True, indeterminate_count=5, verdict="confirmed")
    report.verdicts = [
        StageVerdict(
            stage=1, direction="translational", verdict="confirmed", score=0.98,
            alternative_planets=4, alternative_residue=0, alternative_score=0.57, margin=0.67,
        )
    ]  # fmt: skip
    result.last_report, result.reports = report, 113
    result.recorded = {t: 600 for t in (topics.SIGNALS.name, topics.ENCODERS.name)} | {
        f"/rig/spectrum/sun{k}_{d}": 29 for k in (1, 2) for d in ("translational", "rotational")
    }
    result.lost = [TopicLoss(topics.SIGNALS.name, 458, [(113, 254)])]
    out = io.StringIO()
    print_summary(result, out)
    lines = out.getvalue().splitlines()
    assert max(len(x) for x in lines) <= 80, "\n".join(lines)
    text = out.getvalue()
    assert "verdict stage 1 translational: confirmed" in text
    assert "DATA LOST: /rig/signals: 142 of 600 lost in 1 gap (sequence 113-254)" in text
