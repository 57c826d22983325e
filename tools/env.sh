# Sourced by the Makefile's recipes: the runtime environment of the venv's ROS prefix.
# In wheel mode ros_wheels_bootstrapper sets LD_LIBRARY_PATH itself; with a sourced
# /opt/ros/jazzy the venv prefix (where planetary_rig_msgs is installed) must be added.
venv=${1:-.venv}
venv=$(cd "$venv" && pwd)
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
if [[ "${ROS_DISTRO:-}" == "jazzy" && -n "${AMENT_PREFIX_PATH:-}" ]]; then
    export AMENT_PREFIX_PATH="$venv:$AMENT_PREFIX_PATH"
    export LD_LIBRARY_PATH="$venv/lib:${LD_LIBRARY_PATH:-}"
fi
export PATH="$venv/bin:$PATH"
