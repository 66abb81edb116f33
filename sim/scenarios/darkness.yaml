# Darkness (paper Sec. V-B3): a dark room with two illuminated spots on the floor and a wall
# between them; the path is a rectangle of four waypoints flown at 1 m/s without any heading
# reference (heading free: no yaw cost). The spots are the only features: losing both makes the
# VIO drift and, after 0.5 s, lose track. Both spots lie south of the path; from the west part
# of the first leg only spot 1 is visible, from the east part only spot 2 (the wall hides the
# other), in between both: the vehicle has to hand over from one spot to the other.
# Start heading: facing the spots (-90 deg), so that the VIO initialises on spot 1 in both modes.
name: darkness
duration_s: 15
seed: 1
start: { position: [0, 0, 1.0], yaw_deg: -90 }
reference:
  type: waypoints
  speed_m_s: 1.0
  heading: free
  yaw_deg: null
  waypoints: [[4.0, 0, 1.0], [4.0, 2.0, 1.0], [0, 2.0, 1.0], [0, 0, 1.0]]
poi: { type: feature_centroid }
landmarks:
  - { type: spot, center: [0.8, -1.2, 0.0], radius_m: 0.35, features: 25 }
  - { type: spot, center: [3.2, -1.2, 0.0], radius_m: 0.35, features: 25 }
occluders:
  - { type: wall, center: [2.0, -1.3, 1.0], size_m: [0.05, 1.4, 2.0] }
