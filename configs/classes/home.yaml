# Home scenes: the report's 13 point categories (ids 1..13), 0 = free, 255 = unobserved/ignore.
# The report's main table averages classes 1..12 ("other" is not reported).
name: home
free_id: 0
ignore_id: 255
classes:
  - {id: 0, name: free, color: [0, 0, 0]}
  - {id: 1, name: pedestrian, color: [230, 25, 75]}
  - {id: 2, name: robot, color: [245, 130, 48]}
  - {id: 3, name: chair, color: [255, 225, 25]}
  - {id: 4, name: table, color: [170, 110, 40]}
  - {id: 5, name: floor, color: [175, 175, 175]}
  - {id: 6, name: wall, color: [220, 190, 255]}
  - {id: 7, name: window, color: [70, 240, 240]}
  - {id: 8, name: door, color: [128, 0, 0]}
  - {id: 9, name: plant, color: [60, 180, 75]}
  - {id: 10, name: appliance, color: [0, 130, 200]}
  - {id: 11, name: furniture, color: [145, 30, 180]}
  - {id: 12, name: objects, color: [240, 50, 230]}
  - {id: 13, name: other, color: [128, 128, 0]}
evaluated: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
dynamic: [1, 2]
