# sylva label grouping: simulator ids (ontology.csv) -> the six terrain classes of ch. 9 + other
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id of the simulator's ontology.csv appears below. Building and fence are one class
# (Table 9.1's wall/building); grass, bush and tree canopy are vegetation.
name: sim-terrain
source: sim
classes:
  - {name: trunk, color: [20, 60, 110]}  # BGR
  - {name: human, color: [30, 30, 255]}  # BGR
  - {name: wall_building, color: [80, 120, 200]}  # BGR
  - {name: sky, color: [235, 206, 135]}  # BGR
  - {name: vegetation, color: [0, 170, 0]}  # BGR
  - {name: road, color: [128, 128, 128]}  # BGR
  - {name: other, color: [60, 160, 220]}  # BGR
map:
  0: ignore  # unlabelled
  1: sky  # sky
  2: other  # soil
  3: road  # road
  4: vegetation  # grass
  5: vegetation  # bush
  6: vegetation  # tree_canopy
  7: trunk  # tree_trunk
  8: human  # human
  9: wall_building  # building
  10: other  # wire_pole
  11: wall_building  # fence
  12: other  # vehicle
  13: other  # water
  14: other  # rock
