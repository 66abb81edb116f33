# circle-2ms with every fault type of DESIGN.md injected, one after the other. The firmware must
# handle each (fallback, recovery): no crash, no non-finite or out-of-bounds command.
name: circle-2ms-faults
duration_s: 20
seed: 1
start: { position: [2.0, 0, 1.0], yaw_deg: 180 }
reference: { type: circle, center: [0, 0, 1.0], radius_m: 2.0, speed_m_s: 2.0, ramp_s: 3.0, heading: free }
poi: { type: feature_centroid }
landmarks:
  - { type: box, center: [0, 0, 0.25], size_m: [0.6, 0.6, 0.5], features: 60 }
  - { type: box, center: [0.15, -0.1, 0.65], size_m: [0.35, 0.35, 0.3], features: 30 }
faults:
  - { type: estimate_nan, at_s: 5.0, duration_s: 0.05 }
  - { type: estimate_stale, at_s: 6.0, duration_s: 0.1 }
  - { type: estimate_jump, at_s: 7.0, duration_s: 0.01, magnitude_m: 0.3, direction: [1, 0, 0] }
  - { type: poi_behind_camera, at_s: 8.0, duration_s: 0.2 }
  - { type: compute_delay, at_s: 9.0, duration_s: 0.05, delay_ms: 15 }
  - { type: reference_nan, at_s: 10.0, duration_s: 0.05 }
  - { type: reference_jump, at_s: 11.0, duration_s: 1.0, magnitude_m: 0.3, direction: [0, 0, 1] }
  - { type: motor_weak, at_s: 13.0, duration_s: 1.0, motor: 2, factor: 0.8 }
  - { type: gust, at_s: 15.0, duration_s: 0.5, magnitude_m_s: 3.0, direction: [1, 1, 0] }
  - { type: features_lost, at_s: 17.0, duration_s: 0.2 }
