"""ROS 2 nodes of eco_driver: thin adapters over the pure driver logic (rclpy, one executor each)."""
