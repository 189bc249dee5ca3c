# Quick industrial dataset: a hall with conveyors, racks, pallets, carts, AGVs and people.
name: industrial_quick
scene_type: industrial
rig: rig/humanoid_head.yaml
classes: classes/industrial.yaml
grid: {range_m: [-10.0, -10.0, -1.5, 10.0, 10.0, 0.9], voxel_m: 0.1}
images: {scale: 0.25, format: png}
seed: 7
clips: {train: 2, val: 1, frames: 36}
scene: {size_min_m: [20.0, 15.0], size_max_m: [28.0, 20.0], pedestrians: 3, special_postures: 2, robots: 2, carts: 2}
