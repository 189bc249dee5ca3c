# Outdoor scenes: the report's 12 point categories (ids 1..12), 0 = free, 255 = ignore.
name: outdoor
free_id: 0
ignore_id: 255
classes:
  - {id: 0, name: free, color: [0, 0, 0]}
  - {id: 1, name: pedestrian, color: [230, 25, 75]}
  - {id: 2, name: bicycle, color: [255, 225, 25]}
  - {id: 3, name: vehicle, color: [0, 130, 200]}
  - {id: 4, name: road, color: [128, 128, 128]}
  - {id: 5, name: curb, color: [200, 200, 200]}
  - {id: 6, name: building, color: [220, 190, 255]}
  - {id: 7, name: pole, color: [245, 130, 48]}
  - {id: 8, name: tree, color: [0, 128, 0]}
  - {id: 9, name: shrub, color: [60, 180, 75]}
  - {id: 10, name: grass, color: [170, 255, 195]}
  - {id: 11, name: obstacle, color: [128, 0, 0]}
  - {id: 12, name: others, color: [128, 128, 0]}
evaluated: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]
dynamic: [1, 2, 3]
