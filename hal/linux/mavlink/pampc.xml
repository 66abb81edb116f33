<?xml version="1.0"?>
<!-- The project's own MAVLink message (dialect "pampc"). Message id range: 44100 is claimed by
     no dialect of mavlink/mavlink (common 0-299 / 300-10000, uAvionix 10001-10999,
     ardupilotmega 11000-11999, icarous 42000-42999, storm32 60000-60049).
     The codec (hal/linux/mavlink/messages.hpp) hard-codes the same field table; the test
     MavlinkCrosscheck.AgainstNodeMavlink computes CRC_EXTRA from THIS file with
     mavlink-mappings-gen and compares. Change both together. -->
<mavlink>
  <version>1</version>
  <dialect>0</dialect>
  <enums>
    <enum name="PAMPC_POI_FLAGS" bitmask="true">
      <description>Flags of PAMPC_POI.</description>
      <entry value="1" name="PAMPC_POI_FLAGS_VALID">
        <description>A point of interest is present (features are tracked or a point is set).</description>
      </entry>
    </enum>
  </enums>
  <messages>
    <message id="44100" name="PAMPC_POI">
      <description>Point of interest for perception-aware control: the centroid of the features the visual front end tracks (or a fixed / moving point), in the same local frame as ODOMETRY.</description>
      <field type="uint64_t" name="time_usec" units="us">Time of validity, sender's clock (UNIX epoch or since boot).</field>
      <field type="uint8_t" name="frame_id" enum="MAV_FRAME">Frame of position and velocity: MAV_FRAME_LOCAL_NED (1); other frames are rejected by the receiver.</field>
      <field type="float" name="x" units="m">Position, x (north).</field>
      <field type="float" name="y" units="m">Position, y (east).</field>
      <field type="float" name="z" units="m">Position, z (down).</field>
      <field type="float" name="vx" units="m/s">Velocity, x (north).</field>
      <field type="float" name="vy" units="m/s">Velocity, y (east).</field>
      <field type="float" name="vz" units="m/s">Velocity, z (down).</field>
      <field type="uint16_t" name="tracked_features">Number of features the front end tracks now.</field>
      <field type="uint8_t" name="flags" enum="PAMPC_POI_FLAGS" display="bitmask">PAMPC_POI_FLAGS.</field>
    </message>
  </messages>
</mavlink>
