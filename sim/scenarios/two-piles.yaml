# Two piles (for poi.clusters): the hover-to-hover jump of hover-to-hover.yaml with two box
# piles beyond the goal, 2.4 m apart, one on either side of the path. Seen from the goal they
# lie about 42 deg left and right of the heading, near the image's side edges (half-angle
# 51 deg): the centroid of the features is empty floor between them, and keeping it centred
# does not keep both piles in view while the vehicle pitches and the features of one pile
# outnumber the other's. With poi.clusters = 2 each pile is a point with its own
# field-of-view rows (docs/perception.md, "Several points").
name: two-piles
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
  - { type: box, center: [3.3, -1.2, 0.25], size_m: [0.6, 0.6, 0.5], features: 45 }
  - { type: box, center: [3.3, 1.2, 0.25], size_m: [0.6, 0.6, 0.5], features: 45 }
