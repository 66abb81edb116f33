# Circle at 3 m/s around a pile of textured boxes in an otherwise texture-poor room (paper
# Sec. V-B1). The boxes are the only features, so the VIO needs them in view.
# Heading rule: free (no heading reference), as the paper's PAMPC decides the heading itself;
# with --perception off the same MPC keeps its initial heading.
name: circle-3ms
duration_s: 20
seed: 1
start: { position: [2.0, 0, 1.0], yaw_deg: 180 }   # on the circle, facing the pile
reference:
  type: circle
  center: [0, 0, 1.0]
  radius_m: 2.0
  speed_m_s: 3.0
  ramp_s: 3.0
  heading: free
poi: { type: feature_centroid }
landmarks:
  - { type: box, center: [0, 0, 0.25], size_m: [0.6, 0.6, 0.5], features: 60 }
  - { type: box, center: [0.15, -0.1, 0.65], size_m: [0.35, 0.35, 0.3], features: 30 }
