# The rig-layout experiment (docs/RIG.md, "What a layout costs in accuracy"): home_quick's scenes
# and walks (the same seed, clips and frames) with the robot's own body in view, carrying a box
# (data/sim/ego_body.h; the body keys' defaults are configs/body/humanoid.yaml's), seen by the
# report's head rig. layout_chest.yaml is the same with the sensors on the chest.
base: home_quick.yaml
name: layout_head
ego_body: {enabled: true, carry_box: true}
