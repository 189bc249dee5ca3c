# Occ3D-nuScenes (CVPR 2023 challenge): 18 ids, free = 17 (the last id); mean over 0..16
# ("others" included, as the organisers kept it).
name: occ3d
free_id: 17
ignore_id: 255
classes:
  - {id: 0, name: others, color: [0, 0, 0]}
  - {id: 1, name: barrier, color: [255, 120, 50]}
  - {id: 2, name: bicycle, color: [255, 192, 203]}
  - {id: 3, name: bus, color: [255, 255, 0]}
  - {id: 4, name: car, color: [0, 150, 245]}
  - {id: 5, name: construction_vehicle, color: [0, 255, 255]}
  - {id: 6, name: motorcycle, color: [200, 180, 0]}
  - {id: 7, name: pedestrian, color: [255, 0, 0]}
  - {id: 8, name: traffic_cone, color: [255, 240, 150]}
  - {id: 9, name: trailer, color: [135, 60, 0]}
  - {id: 10, name: truck, color: [160, 32, 240]}
  - {id: 11, name: driveable_surface, color: [255, 0, 255]}
  - {id: 12, name: other_flat, color: [139, 137, 137]}
  - {id: 13, name: sidewalk, color: [75, 0, 75]}
  - {id: 14, name: terrain, color: [150, 240, 80]}
  - {id: 15, name: manmade, color: [230, 230, 250]}
  - {id: 16, name: vegetation, color: [0, 175, 0]}
  - {id: 17, name: free, color: [255, 255, 255]}
evaluated: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]
dynamic: [2, 3, 4, 5, 6, 7, 9, 10]
