"""The judged spectra's float32[] fields: numpy values go in whole, exact to float32, NaN
marks included, whether or not rosidl checks the fields (ROS_PYTHON_CHECK_FIELDS)."""

import numpy as np
import pytest

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("check_fields", [False, True])
def test_float32_fields_take_numpy_values_whole(check_fields):
    from planetary_rig_msgs.msg import Spectrum
    from rclpy.serialization import deserialize_message, serialize_message

    from planetary_ros.nodes.spectrum_analyser import _floats

    values = np.array([1.5, np.nan, -3.0, 1e30, 2.0 / 3.0])  # float64, as the spectra are
    msg = Spectrum()
    msg._check_fields = check_fields  # what ROS_PYTHON_CHECK_FIELDS=1 sets
    msg.amplitudes = _floats(values)
    msg.tuning_db = _floats(values[::-1])  # not contiguous
    back = deserialize_message(serialize_message(msg), Spectrum)
    want = values.astype(np.float32)
    assert np.array_equal(np.frombuffer(back.amplitudes, np.float32), want, equal_nan=True)
    assert np.array_equal(np.frombuffer(back.tuning_db, np.float32), want[::-1], equal_nan=True)
