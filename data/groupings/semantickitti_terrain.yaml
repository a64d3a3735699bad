# sylva label grouping: SemanticKITTI ids -> the six terrain classes of ch. 9 + other
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id of semantic-kitti.yaml appears below. The issue's map: trunk 71, person 30, building 50,
# vegetation 70, road 40. SemanticKITTI has no sky (and no lidar return from it): "sky" is never
# reached. Fence 51 is ignored rather than wall_building so that the class is the issue's building
# alone; 72 terrain (grass and soil under one label) is ignored, as in semantickitti-vegetation.
name: semantickitti-terrain
source: semantickitti
classes:
  - {name: trunk, color: [20, 60, 110]}  # BGR
  - {name: human, color: [30, 30, 255]}  # BGR
  - {name: wall_building, color: [80, 120, 200]}  # BGR
  - {name: sky, color: [235, 206, 135]}  # BGR
  - {name: vegetation, color: [0, 170, 0]}  # BGR
  - {name: road, color: [128, 128, 128]}  # BGR
  - {name: other, color: [60, 160, 220]}  # BGR
map:
  0: ignore  # unlabeled
  1: ignore  # outlier
  10: other  # car
  11: other  # bicycle
  13: other  # bus
  15: other  # motorcycle
  16: other  # on-rails
  18: other  # truck
  20: other  # other-vehicle
  30: human  # person
  31: other  # bicyclist
  32: other  # motorcyclist
  40: road  # road
  44: other  # parking
  48: other  # sidewalk
  49: other  # other-ground
  50: wall_building  # building
  51: ignore  # fence - not the issue's building class
  52: other  # other-structure
  60: road  # lane-marking - painted road
  70: vegetation  # vegetation
  71: trunk  # trunk
  72: ignore  # terrain - grass and soil under one label
  80: other  # pole
  81: other  # traffic-sign
  99: other  # other-object
  252: other  # moving-car
  253: other  # moving-bicyclist
  254: human  # moving-person
  255: other  # moving-motorcyclist
  256: other  # moving-on-rails
  257: other  # moving-bus
  258: other  # moving-truck
  259: other  # moving-other-vehicle
