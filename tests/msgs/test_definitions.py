"""Message definitions: dependency parsing, schema layout, schemas written by other tools."""

import re

import pytest
from rosbags.typesys import Stores, get_typestore

from planetary_ros.msgs.definitions import (
    SCHEMA_SEPARATOR,
    dependencies_of,
    installed,
    normalize_type,
    rosbag2_schema,
    types_from_schema,
)
from planetary_ros.msgs.errors import MessageError
from planetary_ros.msgs.qos import LATCHED, SENSOR_DATA, QosProfile, dump_profiles, load_profiles

MSG = """\
# A comment naming geometry_msgs/Point must not count
int32 MODE_A=1             # a constant
string<=8 NAME="x"         # a bounded string constant
std_msgs/Header header
Local[] locals             # same-package reference
builtin_interfaces/Time[4] stamps
float64[<=3] bounded
string<=10 label
geometry_msgs/Point p
"""


def test_dependencies_skip_comments_constants_and_primitives():
    assert dependencies_of(MSG, "pkg") == [
        "std_msgs/msg/Header",
        "pkg/msg/Local",
        "builtin_interfaces/msg/Time",
        "geometry_msgs/msg/Point",
    ]


@pytest.mark.parametrize("bad", ["Header", "a/b/c/d", "pkg/srv/Thing", "/x", ""])
def test_bad_type_names_are_refused(bad):
    with pytest.raises(MessageError, match="expected 'pkg/msg/Type'"):
        normalize_type(bad)


def test_normalize_type_accepts_both_forms():
    assert normalize_type("std_msgs/String") == "std_msgs/msg/String"
    assert normalize_type("std_msgs/msg/String") == "std_msgs/msg/String"


def test_header_schema_has_the_rosbag2_layout():
    schema = installed().schema("std_msgs/msg/Header")
    own, dep = schema.split(f"{SCHEMA_SEPARATOR}\n")
    assert own == installed().text("std_msgs/msg/Header")
    assert dep.startswith("MSG: builtin_interfaces/Time\n")  # as the field names it


def test_schemas_of_either_delimiter_form_read_back_alike():
    """rosbag2's form (MSG: pkg/Type) is written; the documented one (pkg/msg/Type), which
    older bags and other tools carry, still reads, and is rewritten when copied."""
    schema = installed().schema("planetary_rig_msgs/msg/RigInfo")
    old = re.sub(r"^MSG: (\w+)/(\w+)$", r"MSG: \1/msg/\2", schema, flags=re.MULTILINE)
    assert old != schema
    assert rosbag2_schema(old) == schema
    msgtype = "planetary_rig_msgs/msg/RigInfo"
    assert types_from_schema(msgtype, old).keys() == types_from_schema(msgtype, schema).keys()


def test_schema_written_by_rosbags_parses():
    store = get_typestore(Stores.ROS2_JAZZY)
    text, _ = store.generate_msgdef("sensor_msgs/msg/Imu", ros_version=2)
    types = types_from_schema("sensor_msgs/msg/Imu", text)
    assert {"sensor_msgs/msg/Imu", "std_msgs/msg/Header", "geometry_msgs/msg/Quaternion"} <= set(
        types
    )


def test_type_hash_of_a_common_type_equals_rosbags_own():
    store = get_typestore(Stores.ROS2_JAZZY)
    assert installed().type_hash("sensor_msgs/msg/Imu") == store.hash_rihs01("sensor_msgs/msg/Imu")


def test_qos_round_trips_and_reads_v8_integer_enums():
    profiles = [SENSOR_DATA, LATCHED]
    assert load_profiles(dump_profiles(profiles)) == profiles
    v8 = "- history: 1\n  depth: 7\n  reliability: 2\n  durability: 1\n  liveliness: 1\n"
    (p,) = load_profiles(v8)
    assert (p.history, p.depth, p.reliability, p.durability) == (
        "keep_last",
        7,
        "best_effort",
        "transient_local",
    )


def test_bad_qos_names_the_key():
    with pytest.raises(MessageError, match="QoS reliability: 'sometimes'"):
        QosProfile(reliability="sometimes")
