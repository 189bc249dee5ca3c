# Industrial scenes: the report's 8 point categories (ids 1..8), 0 = free, 255 = ignore.
name: industrial
free_id: 0
ignore_id: 255
classes:
  - {id: 0, name: free, color: [0, 0, 0]}
  - {id: 1, name: pedestrian, color: [230, 25, 75]}
  - {id: 2, name: floor, color: [175, 175, 175]}
  - {id: 3, name: wall, color: [220, 190, 255]}
  - {id: 4, name: conveyor, color: [0, 130, 200]}
  - {id: 5, name: static_objects, color: [170, 110, 40]}
  - {id: 6, name: dynamic_objects, color: [255, 225, 25]}
  - {id: 7, name: robot, color: [245, 130, 48]}
  - {id: 8, name: others, color: [128, 128, 0]}
evaluated: [1, 2, 3, 4, 5, 6, 7]
dynamic: [1, 6, 7]
