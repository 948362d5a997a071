<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS participant profile of the recorder (wheelleg_bag/ros/recorder_node.py).
     The recorder announces itself every 0.2 s instead of Fast DDS's 3 s, so that a node
     started after it discovers it within a few tenths of a second (measured here: a new
     publisher matched the recorder in <= 0.45 s, against up to 2.5 s with the default),
     and its first messages are recorded. Used only when FASTRTPS_DEFAULT_PROFILES_FILE
     is not set already. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="wheelleg_recorder" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>200000000</nanosec></leaseAnnouncement>
            <initialAnnouncements>
              <count>20</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
