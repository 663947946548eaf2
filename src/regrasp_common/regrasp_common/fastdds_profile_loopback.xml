<?xml version="1.0" encoding="UTF-8"?>
<!-- Loopback only (regrasp_common.ros_env uses it when ROS_AUTOMATIC_DISCOVERY_RANGE is LOCALHOST
     and the user gave no profile of their own): UDPv4 on 127.0.0.1 alone (the interface
     whitelist: no socket on another interface, no datagram sent to one) plus shared memory, and no
     built-in transports. Fast discovery between processes on this host: 20 initial announcements
     100 ms apart. docs/faults.md, "DDS stays on loopback", has what `ss -uanp` shows with it. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>regrasp_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>regrasp_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="regrasp_participant_loopback" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>regrasp_shm</transport_id>
        <transport_id>regrasp_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>20</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
