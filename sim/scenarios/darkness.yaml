# Darkness (paper Sec. V-B3): a dark room with two illuminated spots on the floor and a wall
# between them; the path is a rectangle of four waypoints without any heading reference. The
# spots are the only features: losing them makes the VIO drift and, after 0.5 s, lose track.
name: darkness
duration_s: 16
seed: 1
start: { position: [0, 0, 1.0], yaw_deg: 90 }
reference:
  type: waypoints
  speed_m_s: 1.0
  heading: free
  yaw_deg: null
  waypoints: [[3.0, 0, 1.0], [3.0, 2.5, 1.0], [0, 2.5, 1.0], [0, 0, 1.0]]
poi: { type: feature_centroid }
landmarks:
  - { type: spot, center: [1.5, 3.6, 0.0], radius_m: 0.35, features: 25 }
  - { type: spot, center: [1.5, -1.1, 0.0], radius_m: 0.35, features: 25 }
occluders:
  - { type: wall, center: [1.5, 1.25, 1.0], size_m: [1.4, 0.05, 2.0] }
