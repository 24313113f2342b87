"""ROS 2 component nodes: one rclpy Node per report subsystem, thin adapters over core blocks.

``engine``, ``drivetrain``, ``wheel``, ``vehicle``, ``controller``, ``road`` (the six subsystems),
``driver`` (the pedal input and /driver/pedal_applied), ``standard`` (/clock, /odom,
/joint_states, /dashboard, /diagnostics on the simulator's node), ``component`` (the base class:
parameters with descriptors, declared input and output topics), ``dashboard_summary`` (a separate
process that prints a drive's summary from /dashboard).
"""
