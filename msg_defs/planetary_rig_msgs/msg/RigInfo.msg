# Description of the running rig, published once with transient_local durability so any
# late subscriber can analyse the signals without the config file.

# stamp: when the rig (or the bag it came from) started.
std_msgs/Header header

# Config name ("model1", "rig", ...) or the YAML path it came from.
string config_name

# The fully resolved config (after base: inheritance) as YAML, SI units.
string config_yaml

# One entry per stage, input stage first.
StageInfo[] stages

# Input shaft (sun 1) speed [rpm] and output shaft (carrier 2) speed [rpm].
float64 input_speed_rpm
float64 output_speed_rpm

# Static input torque [N*m] and load torque at the output [N*m].
float64 input_torque_nm
float64 load_torque_nm

# Overall speed ratio input/output [-].
float64 ratio

# The predicted tuning law, one entry per (stage family, harmonic).
TuningLawEntry[] law
