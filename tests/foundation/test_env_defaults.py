"""The DDS defaults of env.sh / make test are in force inside tests."""

import os

import rclpy


def test_discovery_is_localhost_only():
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


def test_private_domain_id():
    domain_id = int(os.environ["ROS_DOMAIN_ID"])
    assert os.environ["ECO_SIM_TEST_DOMAIN_ID"] == str(domain_id)
    assert 1 <= domain_id <= 100


def test_rclpy_context_uses_the_test_domain_and_fast_dds():
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        assert context.get_domain_id() == int(os.environ["ROS_DOMAIN_ID"])
        assert rclpy.get_rmw_implementation_identifier() == "rmw_fastrtps_cpp"
    finally:
        rclpy.shutdown(context=context)


def test_source_tree_is_on_the_path():
    import eco_sim

    # pytest.ini's pythonpath: tests import the package from ros_ws/src, not an install copy.
    assert os.path.join("ros_ws", "src", "eco_sim", "eco_sim") in eco_sim.__file__
