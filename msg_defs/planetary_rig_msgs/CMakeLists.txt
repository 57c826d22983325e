cmake_minimum_required(VERSION 3.8)
project(planetary_rig_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

# Order matters only for readability: rosidl resolves intra-package references itself.
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SignalBlock.msg"
  "msg/EncoderEdges.msg"
  "msg/EncoderBlock.msg"
  "msg/StageInfo.msg"
  "msg/TuningLawEntry.msg"
  "msg/RigInfo.msg"
  "msg/HarmonicEntry.msg"
  "msg/StageVerdict.msg"
  "msg/TuningReport.msg"
  "msg/SpectrumLine.msg"
  "msg/Spectrum.msg"
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
