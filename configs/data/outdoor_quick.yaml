# Quick outdoor dataset: a street block with road, curbs, sidewalks, grass, buildings, poles,
# trees, shrubs, parked and driving vehicles, cyclists, pedestrians and obstacles.
name: outdoor_quick
scene_type: outdoor
rig: rig/humanoid_head.yaml
classes: classes/outdoor.yaml
grid: {range_m: [-10.0, -10.0, -1.5, 10.0, 10.0, 0.9], voxel_m: 0.1}
images: {scale: 0.25, format: png}
seed: 11
clips: {train: 2, val: 1, frames: 36}
scene: {size_min_m: [40.0, 0.0], size_max_m: [60.0, 0.0], pedestrians: 4, special_postures: 2, vehicles: 4, bicycles: 2}
