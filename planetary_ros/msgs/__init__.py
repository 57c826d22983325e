"""The rig's messages without rclpy: definitions, numpy blocks, QoS records, topic names.

- :mod:`.definitions` owns message definitions (the installed ``.msg`` files, ``ros2msg``
  schemas, type hashes, a rosbags typestore for CDR);
- :mod:`.blocks` converts signal and encoder blocks between numpy arrays and messages;
- :mod:`.sim_blocks` turns a simulated block into those messages;
- :mod:`.riginfo` builds the ``RigInfo`` of a gear set and reads back what an analyser needs;
- :mod:`.qos` holds the QoS profiles, as rosbag2 records them;
- :mod:`.topics` names the rig's topics and message types.

The nodes publish these bytes, the bag layer stores them, and the runs read them back; the
same code serves all three, so a recorded bag holds exactly what went over the wire.
"""

from planetary_ros.exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "MessageError": "errors",
        "SignalBlockData": "blocks",
        "EncoderBlockData": "blocks",
        "EncoderEdgesData": "blocks",
        "RigDescription": "riginfo",
        "rig_description": "riginfo",
        "rig_info_message": "riginfo",
        "rig_from_info": "riginfo",
        "QosProfile": "qos",
        "Topic": "topics",
        "SIGNALS": "topics",
        "ENCODERS": "topics",
        "RIG_INFO": "topics",
        "TUNING_REPORT": "topics",
        "DIAGNOSTICS": "topics",
        "installed": "definitions",
    },
)
