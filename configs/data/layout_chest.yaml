# layout_head.yaml with the sensors on the chest (configs/rig/humanoid_chest.yaml): the same scenes,
# walks, body and box; only the rig differs.
base: layout_head.yaml
name: layout_chest
rig: rig/humanoid_chest.yaml
