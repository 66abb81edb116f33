# Hover-to-hover (paper Sec. V-B2): a 2 m jump forward, along the camera's viewing direction,
# at equal height. The box pile stands ahead beyond the goal and is the point of interest: to
# accelerate the vehicle pitches nose down, which tilts the 45-deg-down camera away from the
# boxes (they leave the image at the top).
name: hover-to-hover
duration_s: 8
seed: 1
start: { position: [0, 0, 1.0], yaw_deg: 0 }
reference:
  type: hover
  position: [2.0, 0, 1.0]
  start_s: 1.0          # the setpoint jumps from the start to the goal at this time
  heading: fixed
  yaw_deg: 0
poi: { type: feature_centroid }
landmarks:
  - { type: box, center: [3.3, 0, 0.25], size_m: [0.6, 0.8, 0.5], features: 60 }
  - { type: box, center: [3.3, 0.1, 0.65], size_m: [0.4, 0.4, 0.3], features: 30 }
