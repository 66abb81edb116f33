# Hover with a free heading while the point of interest sits far off the optical axis (issue:
# a perception residual without the false minimum behind the camera). A forward-looking camera
# at 1 m height, the point 2 m away at camera height, poi.position at azimuth 150 deg by default
# (150 deg off the optical axis); fly other angles with --set poi.position=[x, y, 1].
# Texture all around (eight floor spots) keeps the VIO alive whichever way the camera turns.
name: poi-off-axis
duration_s: 8
seed: 1
start: { position: [0, 0, 1.0], yaw_deg: 0 }
reference:
  type: hover
  position: [0, 0, 1.0]
  heading: free
  yaw_deg: null
poi: { type: fixed, position: [-1.7320508, 1.0, 1.0] }
camera: { q_B_C: [0.5, -0.5, 0.5, -0.5] }   # optical axis along body x (forward)
landmarks:
  - { type: spot, center: [3.0, 0.0, 0.0], radius_m: 0.5, features: 15 }
  - { type: spot, center: [2.1, 2.1, 0.0], radius_m: 0.5, features: 15 }
  - { type: spot, center: [0.0, 3.0, 0.0], radius_m: 0.5, features: 15 }
  - { type: spot, center: [-2.1, 2.1, 0.0], radius_m: 0.5, features: 15 }
  - { type: spot, center: [-3.0, 0.0, 0.0], radius_m: 0.5, features: 15 }
  - { type: spot, center: [-2.1, -2.1, 0.0], radius_m: 0.5, features: 15 }
  - { type: spot, center: [0.0, -3.0, 0.0], radius_m: 0.5, features: 15 }
  - { type: spot, center: [2.1, -2.1, 0.0], radius_m: 0.5, features: 15 }
