<?xml version="1.0"?>
<!-- The project's own MAVLink messages (dialect "pampc"). Message id range: 44100-44102 is claimed by
     no dialect of mavlink/mavlink (common 0-299 / 300-10000, uAvionix 10001-10999,
     ardupilotmega 11000-11999, icarous 42000-42999, storm32 60000-60049).
     The codec (hal/linux/mavlink/messages.hpp) hard-codes the same field tables; the test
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
    <message id="44101" name="PAMPC_TELEMETRY">
      <description>What the perception-aware MPC plans and how its solver does, at a configured rate: the solution's positions at 8 nodes spread over the horizon, the point of interest's image position at each, the solver's status and the tick's compute times.</description>
      <field type="uint64_t" name="time_usec" units="us">Board time of the control tick.</field>
      <field type="uint32_t" name="tick">Control tick index.</field>
      <field type="float[8]" name="x" units="m">Planned position, north (LOCAL_NED), at the plan points.</field>
      <field type="float[8]" name="y" units="m">Planned position, east.</field>
      <field type="float[8]" name="z" units="m">Planned position, down.</field>
      <field type="float[8]" name="poi_u" units="px">Point of interest in the image at the plan points, from the principal point, right; NaN: none or not in front of the camera.</field>
      <field type="float[8]" name="poi_v" units="px">Same, down.</field>
      <field type="float" name="plan_dt" units="s">Time between two plan points.</field>
      <field type="float" name="feedback_us" units="us">Compute of the feedback phase (inputs to command sent).</field>
      <field type="float" name="prepare_us" units="us">Compute of the preparation phase.</field>
      <field type="float" name="total_us" units="us">Compute of the whole tick.</field>
      <field type="uint16_t" name="fallback_reasons" display="bitmask">Why the controller fell back this tick (FallbackReason bits; 0: none).</field>
      <field type="uint16_t" name="qp_iterations">Iterations of the feedback's QP.</field>
      <field type="uint8_t" name="operator_mode">Operator mode (0 standby, 1 ready, 2 hold, 3 takeoff, 4 goal, 5 land, 6 landed, 7 lost; 255: the modes are off).</field>
      <field type="uint8_t" name="source">Which law produced the command (0 PAMPC, 1 shifted solution, 2 hover hold, 3 idle).</field>
      <field type="uint8_t" name="solver_status">Status of the feedback (firmware/common/status.hpp).</field>
      <field type="uint8_t" name="solver_layer">Where that status was decided (StatusLayer).</field>
      <field type="uint8_t" name="plan_points">Valid plan points (0: no plan yet).</field>
    </message>
    <message id="44102" name="PAMPC_TRAJECTORY">
      <description>A trajectory for the operator modes, from the ground station: a circle (kind 1: centre in x[0], y[0], z[0], radius, laps, top speed; starts and ends east of the centre at rest; yaw_mode 0 faces the centre, 1 along the path) or waypoints (kind 2: count points with their headings, flown as rest-to-rest moves at speed).</description>
      <field type="float[8]" name="x" units="m">North (LOCAL_NED): the circle's centre in x[0], or the waypoints.</field>
      <field type="float[8]" name="y" units="m">East.</field>
      <field type="float[8]" name="z" units="m">Down.</field>
      <field type="float[8]" name="heading" units="rad">Heading at each waypoint, clockwise from north; NaN: keep the heading.</field>
      <field type="float" name="speed" units="m/s">Top speed.</field>
      <field type="float" name="radius" units="m">Radius of the circle.</field>
      <field type="float" name="laps">Laps of the circle.</field>
      <field type="uint8_t" name="target_system">System ID of the board.</field>
      <field type="uint8_t" name="target_component">Component ID of the board.</field>
      <field type="uint8_t" name="kind">1: circle, 2: waypoints.</field>
      <field type="uint8_t" name="count">Waypoints used (kind 2), 1..8.</field>
      <field type="uint8_t" name="yaw_mode">Circle: 0 face the centre, 1 along the path.</field>
    </message>
  </messages>
</mavlink>
