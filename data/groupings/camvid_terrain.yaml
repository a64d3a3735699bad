# sylva label grouping: CamVid 11-class ids -> the six terrain classes of ch. 9 + other
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every CamVid id appears below. CamVid's Tree covers trees, bushes and hedges with their trunks
# (vegetation; no trunk class, so "trunk" is never reached); Building is wall_building, Fence
# other; RGB only, no lidar: the 2D-only path.
name: camvid-terrain
source: camvid
classes:
  - {name: trunk, color: [20, 60, 110]}  # BGR
  - {name: human, color: [30, 30, 255]}  # BGR
  - {name: wall_building, color: [80, 120, 200]}  # BGR
  - {name: sky, color: [235, 206, 135]}  # BGR
  - {name: vegetation, color: [0, 170, 0]}  # BGR
  - {name: road, color: [128, 128, 128]}  # BGR
  - {name: other, color: [60, 160, 220]}  # BGR
map:
  0: sky  # Sky
  1: wall_building  # Building
  2: other  # Pole
  3: road  # Road
  4: other  # Pavement
  5: vegetation  # Tree
  6: other  # SignSymbol
  7: other  # Fence
  8: other  # Car
  9: human  # Pedestrian
  10: other  # Bicyclist
  11: ignore  # Unlabelled
