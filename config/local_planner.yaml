# The LocalPlanner nodelet (rl2/controller_params.h names; every default is in the settings
# structs of include/rl2/controller.h and the filters' headers): only what differs here.
#
# A command acts a cycle after the scan it answers, and for a cycle: the static guard checks
# two control periods of driving before braking (in-process, in lockstep, one).
static_guard_period: 0.2
