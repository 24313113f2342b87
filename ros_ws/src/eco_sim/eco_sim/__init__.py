"""Eco Sim: a ROS 2 vehicle simulator for eco-driving education.

Subpackages: ``framework`` (block diagram, simulator), ``models`` (vehicle physics),
``config`` (YAML loading and validation); ``errors`` holds the error hierarchy. The block
framework and the models import neither rclpy nor the message packages.
"""

__version__ = "0.1.0"
