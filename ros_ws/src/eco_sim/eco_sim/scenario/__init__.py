"""Scenarios run headless: the scenario's driver blocks and the runner (no ROS)."""
