# Example parameter file of the board binary (pampc-board --params FILE); toolchain/deploy
# copies it to /opt/pampc/etc/pampc.yaml. Units are in the names or the comments.
# controller: names of firmware/control/controller_params.hpp (setParameter), the values are
#   the defaults of that header at the time of writing; list only what you change.
# mavlink: the UDP link to the estimator and PX4 (hal/linux/mavlink/udp_board_io.hpp,
#   UdpLinkParams). NOTE: which of these keys the board binary reads is up to its main
#   (hal/linux/board_main.cpp); this file documents the intended names.

controller:
  Q_pos_xy: 200
  Q_pos_z: 500
  Q_attitude: 50
  Q_velocity: 10
  Q_perception: 20
  Q_perception_velocity: 1
  R_thrust: 1
  R_pitchroll: 1
  R_yaw: 1
  min_thrust: 2.0          # m/s^2, mass-normalised
  max_thrust: 19.62        # m/s^2
  max_bodyrate_xy: 6.0     # rad/s
  max_bodyrate_z: 2.0      # rad/s
  max_velocity: 6.0        # m/s
  horizon_s: 2.0
  dt_s: 0.1
  perception_enabled: 1
  fx: 260                  # px
  fy: 260                  # px
  p_B_C: [0, 0, 0]                                         # m
  q_B_C: [0.2705981, -0.6532815, 0.6532815, -0.2705981]    # w x y z: camera 45 deg down

mavlink:
  bind_address: 0.0.0.0
  bind_port: 14540            # companion side of PX4's offboard link (mavlink-router / PX4 -o)
  remote_address: ""          # empty: answer the peer that sends valid MAVLink
  remote_port: 14580
  sysid: 1                    # same system as the vehicle
  compid: 191                 # MAV_COMP_ID_ONBOARD_COMPUTER
  target_system: 1
  target_component: 1
  hover_thrust_normalised: 0.5   # PX4 MPC_THR_HOVER of THIS vehicle: thrust = c / g * this
  estimate_timeout_s: 0.1     # no ODOMETRY for this long: estimate invalid -> controller falls back
  command_timeout_s: 0.5      # no valid estimate for this long: stop SET_ATTITUDE_TARGET (< COM_OF_LOSS_T = 1 s)
  heartbeat_period_s: 1.0

loop:
  period_s: 0.01             # 100 Hz
  cpu: 3                     # pin the control loop (also CPUAffinity in pampc.service)
  fifo_priority: 80          # SCHED_FIFO priority, <= LimitRTPRIO of pampc.service
