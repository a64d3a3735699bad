# sylva label grouping: SemanticKITTI ids -> vegetation / other (the fusion classifier, ch. 4)
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id of semantic-kitti.yaml appears below, mapped to a class or to "ignore".
# 70 vegetation (foliage, bushes) is vegetation; 71 trunk is other (wood: a solid linear
# structure, not the scattered foliage Table 4.2 describes); 72 terrain is ignored: the class
# mixes grass with bare soil on one label, so neither answer is right on it.
name: semantickitti-vegetation
source: semantickitti
classes:
  - {name: vegetation, color: [0, 200, 0]}  # BGR
  - {name: other, color: [150, 150, 150]}  # BGR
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
  30: other  # person
  31: other  # bicyclist
  32: other  # motorcyclist
  40: other  # road
  44: other  # parking
  48: other  # sidewalk
  49: other  # other-ground
  50: other  # building
  51: other  # fence
  52: other  # other-structure
  60: other  # lane-marking
  70: vegetation  # vegetation
  71: other  # trunk - wood, not foliage
  72: ignore  # terrain - grass and soil under one label
  80: other  # pole
  81: other  # traffic-sign
  99: other  # other-object
  252: other  # moving-car
  253: other  # moving-bicyclist
  254: other  # moving-person
  255: other  # moving-motorcyclist
  256: other  # moving-on-rails
  257: other  # moving-bus
  258: other  # moving-truck
  259: other  # moving-other-vehicle
