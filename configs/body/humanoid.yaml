# The humanoid's body for `hocc rig-coverage` (docs/RIG.md): the head's height above the floor and
# the shape of the body below it (data/sim/ego_body.h, the `ego_body:` keys of a data config; these
# are their defaults). Each pose sets the arms: walk (full swing), carry (a box) or reach (forward).
name: humanoid
head_height_m: 1.45            # the ego origin (the head) above the floor, as the simulator's walk
shape:
  shoulder_width_m: 0.50
  shoulder_drop_m: 0.17
  torso_width_m: 0.30
  torso_depth_m: 0.22
  torso_height_m: 0.60
  arm_length_m: 0.30
  arm_radius_m: 0.05
  arm_swing_deg: 20
  box_size_m: [0.30, 0.40, 0.25]
  box_forward_m: 0.42
  box_drop_m: 0.55
