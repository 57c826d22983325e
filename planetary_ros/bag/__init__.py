"""MCAP / rosbag2 bag I/O without rclpy.

- :class:`BagWriter` writes the rosbag2 (Jazzy) MCAP layout of DESIGN.md;
- :class:`BagReader` reads it back, and reads rosbag2-layout bags of other writers and bare
  ``.mcap`` files, decoding with each bag's own schemas;
- :mod:`.blocks` converts signal and encoder blocks between numpy arrays and messages;
- :mod:`.msgdefs` owns message definitions (schemas, type hashes, typestore);
- :mod:`.qos` and :mod:`.metadata` own what rosbag2 records beside the messages.
"""

from planetary_ros.bag.blocks import EncoderBlockData, EncoderEdgesData, SignalBlockData
from planetary_ros.bag.errors import BagError
from planetary_ros.bag.reader import BagReader, RawMessage, TopicInfo
from planetary_ros.bag.writer import BagWriter

__all__ = [
    "BagError",
    "BagReader",
    "BagWriter",
    "EncoderBlockData",
    "EncoderEdgesData",
    "RawMessage",
    "SignalBlockData",
    "TopicInfo",
]
