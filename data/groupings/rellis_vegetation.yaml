# sylva label grouping: RELLIS-3D ids -> vegetation / other (the fusion classifier, ch. 4)
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id of rellis_ontology.yaml appears below, mapped to a class or to "ignore".
name: rellis-vegetation
source: rellis
classes:
  - {name: vegetation, color: [0, 200, 0]}  # BGR
  - {name: other, color: [150, 150, 150]}  # BGR
map:
  0: ignore  # void - unlabelled
  1: other  # dirt
  3: vegetation  # grass
  4: vegetation  # tree
  5: other  # pole
  6: other  # water
  7: ignore  # sky - no lidar returns
  8: other  # vehicle
  9: other  # object
  10: other  # asphalt
  12: other  # building
  15: other  # log - dead wood, not living vegetation
  17: other  # person
  18: other  # fence
  19: vegetation  # bush
  23: other  # concrete
  27: other  # barrier
  31: other  # puddle
  33: other  # mud
  34: other  # rubble
