# Real-time deployment of the truckseat_sim node: on top of the defaults (or of sim.yaml), pin
# the simulation thread to CPU 1, keep the node's other threads off it, and keep CPU 1 out of
# its idle states while the node paces in real time. See the README, "Real-time deployment".
# Needs write access to /sys/devices/system/cpu/cpu1/power/pm_qos_resume_latency_us (root);
# without it the node warns and runs with the pinning only.
# Use: ros2 run truckseat_ros sim --ros-args --params-file config/realtime.yaml
truckseat_sim:
  ros__parameters:
    thread_priority: 10
    lock_memory: true
    cpu_affinity: 1
    keep_cpu_awake: true
