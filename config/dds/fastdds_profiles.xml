<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS settings for Eco Sim's processes. env.sh points FASTRTPS_DEFAULT_PROFILES_FILE here
  (unless you have set it yourself). rmw_fastrtps_cpp takes its data-writer defaults from this
  file and then applies each topic's ROS QoS (history, depth, reliability, durability), so only
  what ROS QoS cannot say is set here.

  heartbeatPeriod: how often a reliable writer asks its readers what they are missing. A message
  whose first transmission was lost (a reader still matching, or a recorder on a loaded machine
  that fell behind) is repeated only then, and a writer learns that everything has arrived only
  from the answers (wait_for_all_acked). Fast DDS's default is 3 s: a bag could then miss the last
  3 s of a drive whose sim had already exited, and every end of run waited up to 3 s. At 100 ms
  the repeat comes at once and a run's end costs a tenth of a second; the traffic is one small
  packet per writer and reader each 100 ms.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="eco_sim_default_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>100000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
