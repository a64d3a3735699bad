# sylva label grouping: RELLIS-3D ids -> the six terrain classes of ch. 9 + other
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id of rellis_ontology.yaml appears below. RELLIS-3D has no separate trunk class: trunks
# are part of "tree", so "trunk" is never reached here (its rows stay empty). Building, fence and
# barrier are wall_building; grass, tree and bush are vegetation; asphalt and concrete are road.
name: rellis-terrain
source: rellis
classes:
  - {name: trunk, color: [20, 60, 110]}  # BGR
  - {name: human, color: [30, 30, 255]}  # BGR
  - {name: wall_building, color: [80, 120, 200]}  # BGR
  - {name: sky, color: [235, 206, 135]}  # BGR
  - {name: vegetation, color: [0, 170, 0]}  # BGR
  - {name: road, color: [128, 128, 128]}  # BGR
  - {name: other, color: [60, 160, 220]}  # BGR
map:
  0: ignore  # void - unlabelled
  1: other  # dirt
  3: vegetation  # grass
  4: vegetation  # tree - trunks included (no trunk class in RELLIS-3D)
  5: other  # pole
  6: other  # water
  7: sky  # sky
  8: other  # vehicle
  9: other  # object
  10: road  # asphalt
  12: wall_building  # building
  15: other  # log
  17: human  # person
  18: wall_building  # fence
  19: vegetation  # bush
  23: road  # concrete
  27: wall_building  # barrier
  31: other  # puddle
  33: other  # mud
  34: other  # rubble
