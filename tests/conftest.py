"""Pytest setup: DDS stays on this machine, and each pytest run gets its own domain.

Both variables must be set before rclpy (or anything loading an RMW) is imported, and they
are inherited by every process a test starts.
"""

import os

# Fast DDS multicasts discovery on every interface unless told otherwise; nothing may leave
# this machine.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# A domain of its own per test session, so parallel sessions cannot cross-talk. Fast DDS
# accepts 0-232; 1-100 keeps clear of the default 0 and of the high ports.
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))

# One BLAS thread, as every process of ours runs (the CLI, the nodes, Dask's worker
# processes): a multi-threaded BLAS sums in another order, and a sweep run here would
# differ from the same sweep on a cluster in the 11th digit. Before numpy is imported.
from planetary_ros.process_setup import one_blas_thread

one_blas_thread()

from collections.abc import Iterator

import pytest

from tests.helpers.processes import Processes


def ros_available() -> bool:
    try:
        import planetary_rig_msgs.msg  # noqa: F401
        import rclpy  # noqa: F401
    except ImportError:
        return False
    return True


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    # The ROS tests need rclpy and the built interfaces; `make test` always provides both,
    # so a missing one there is a setup failure to report loudly, not to skip quietly.
    if ros_available():
        return
    reason = "rclpy or planetary_rig_msgs missing: run `make setup` (or `make test`)"
    if os.environ.get("PLANETARY_REQUIRE_ROS") == "1":
        raise pytest.UsageError(reason)
    for item in items:
        if "ros" in item.keywords:
            item.add_marker(pytest.mark.skip(reason=reason))


@pytest.fixture
def processes() -> Iterator[Processes]:
    """Child processes of one test (:class:`tests.helpers.processes.Processes`), all ended
    by PID when it ends."""
    procs = Processes()
    try:
        yield procs
    finally:
        procs.stop_all()
