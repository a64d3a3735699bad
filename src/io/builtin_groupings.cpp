// The built-in label groupings: verbatim copies of data/groupings/*.yaml (tests/io/
// point_cloud_grouping_test.cpp fails if a copy drifts from its file). Regenerate by pasting the
// file between the raw-string delimiters.
#include "builtin_groupings.hpp"

namespace sylva::io::detail {

const BuiltinGrouping kBuiltinGroupings[] = {
    {"oakland-structure", "oakland_structure.yaml", R"yaml(# sylva label grouping: Oakland 3-D ids -> structure classes (scatter / linear / surface, Lalonde et al. 2006, dissertation ch. 8)
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id listed in the Oakland headers and .stats files appears below, mapped to a
# class or to "ignore" (excluded from training and scoring).
name: oakland-structure
source: oakland
classes:
  - {name: scatter, color: [0, 200, 0]}  # BGR
  - {name: linear, color: [0, 0, 255]}  # BGR
  - {name: surface, color: [200, 120, 60]}  # BGR
map:
  0: ignore  # error - "error" in the .stats files: not a class
  1000: ignore  # to_label - never labelled
  1001: ignore  # undet - undetermined
  1002: linear  # linear_misc - linear, but wire vs pole/trunk unknown
  1003: surface  # surf_misc - surface, but ground vs facade unknown
  1004: scatter  # scatter_misc - generic scatter, vegetation-like
  1005: ignore  # artifact - scan artifact
  1100: linear  # default_wire
  1101: linear  # wire_bundle
  1102: linear  # isolated_wire
  1103: linear  # utility_pole
  1104: linear  # crossarm - crossarm of a utility pole
  1105: linear  # support_wire - guy wire
  1106: linear  # support_pole
  1107: linear  # lamp_support
  1108: surface  # transformer - pole-mounted box: compact object, not one of the five classes
  1109: ignore  # fire_hydrant - small compact object
  1110: linear  # post
  1111: linear  # sign - sign with its post: thin vertical structure
  1112: linear  # pylon
  1113: ignore  # bench - street furniture
  1114: linear  # lamp - lamp head on its pole
  1115: surface  # traffict_lights - traffic-light box
  1116: linear  # traffic_lights_support
  1117: ignore  # garbage - street furniture
  1118: surface  # crosswalk_light - crosswalk-light box
  1119: linear  # parking_meter - meter on a post
  1200: surface  # load_bearing
  1201: surface  # cliff
  1202: surface  # ground
  1203: surface  # paved_road
  1204: surface  # trail
  1205: surface  # curb
  1206: surface  # walkway
  1207: surface  # guard_rail - vertical barrier, grouped with walls and fences
  1300: scatter  # foliage
  1301: scatter  # grass
  1302: linear  # small_trunk
  1303: linear  # large_trunk
  1304: scatter  # thin_branch - thin branches sit in the canopy
  1305: linear  # thick_branch - thick branches are trunk-like
  1306: scatter  # shrub
  1400: surface  # facade
  1401: surface  # wall
  1402: surface  # stairs - stairs are walkable, load-bearing surfaces
  1403: surface  # door
  1404: surface  # window
  1405: surface  # chimney
  1406: surface  # roof
  1407: surface  # chainlinkfence
  1408: surface  # fence
  1409: surface  # gate
  1410: surface  # ceiling
  1411: surface  # facade_ledge
  1412: linear  # column - building column: a thick vertical pole
  1413: ignore  # mailbox - street furniture
  1414: linear  # handrail - handrail: linear, part of the building
  1415: surface  # stairs_landing - walkable
  1416: surface  # awning
  1417: surface  # wall_parapet
  1500: ignore  # human - humans: not terrain
  1501: ignore  # vehicle - vehicles: not terrain
  1502: ignore  # sedan - vehicle
  1503: ignore  # pickup - vehicle
  1504: ignore  # station_wagon - vehicle
  1505: ignore  # suv - vehicle
  1506: ignore  # trailer - vehicle
  1600: surface  # rock - rock outcrop
  1601: linear  # concertina_wire - concertina wire
  1602: surface  # depression
  1700: ignore  # porto_john - portable toilet: object
  1701: surface  # canopy - canopy: man-made roof, not a facade
  9999: ignore  # legacy - legacy label, no class
)yaml"},
    {"oakland-munoz", "oakland_munoz.yaml", R"yaml(# sylva label grouping: Oakland 3-D ids -> the five classes of Munoz et al. 2009 (vegetation, wire, pole/trunk, ground, facade)
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id listed in the Oakland headers and .stats files appears below, mapped to a
# class or to "ignore" (excluded from training and scoring).
# Humans, vehicles, undetermined and compact street furniture are ignored, as Munoz et al.
# evaluate only the five classes.
name: oakland-munoz
source: oakland
classes:
  - {name: vegetation, color: [0, 200, 0]}  # BGR
  - {name: wire, color: [0, 255, 255]}  # BGR
  - {name: pole_trunk, color: [0, 0, 255]}  # BGR
  - {name: ground, color: [60, 110, 150]}  # BGR
  - {name: facade, color: [200, 120, 60]}  # BGR
map:
  0: ignore  # error - "error" in the .stats files: not a class
  1000: ignore  # to_label - never labelled
  1001: ignore  # undet - undetermined
  1002: ignore  # linear_misc - linear, but wire vs pole/trunk unknown
  1003: ignore  # surf_misc - surface, but ground vs facade unknown
  1004: vegetation  # scatter_misc - generic scatter, vegetation-like
  1005: ignore  # artifact - scan artifact
  1100: wire  # default_wire
  1101: wire  # wire_bundle
  1102: wire  # isolated_wire
  1103: pole_trunk  # utility_pole
  1104: pole_trunk  # crossarm - crossarm of a utility pole
  1105: wire  # support_wire - guy wire
  1106: pole_trunk  # support_pole
  1107: pole_trunk  # lamp_support
  1108: ignore  # transformer - pole-mounted box: compact object, not one of the five classes
  1109: ignore  # fire_hydrant - small compact object
  1110: pole_trunk  # post
  1111: pole_trunk  # sign - sign with its post: thin vertical structure
  1112: pole_trunk  # pylon
  1113: ignore  # bench - street furniture
  1114: pole_trunk  # lamp - lamp head on its pole
  1115: ignore  # traffict_lights - traffic-light box
  1116: pole_trunk  # traffic_lights_support
  1117: ignore  # garbage - street furniture
  1118: ignore  # crosswalk_light - crosswalk-light box
  1119: pole_trunk  # parking_meter - meter on a post
  1200: ground  # load_bearing
  1201: ground  # cliff
  1202: ground  # ground
  1203: ground  # paved_road
  1204: ground  # trail
  1205: ground  # curb
  1206: ground  # walkway
  1207: facade  # guard_rail - vertical barrier, grouped with walls and fences
  1300: vegetation  # foliage
  1301: vegetation  # grass
  1302: pole_trunk  # small_trunk
  1303: pole_trunk  # large_trunk
  1304: vegetation  # thin_branch - thin branches sit in the canopy
  1305: pole_trunk  # thick_branch - thick branches are trunk-like
  1306: vegetation  # shrub
  1400: facade  # facade
  1401: facade  # wall
  1402: ground  # stairs - stairs are walkable, load-bearing surfaces
  1403: facade  # door
  1404: facade  # window
  1405: facade  # chimney
  1406: facade  # roof
  1407: facade  # chainlinkfence
  1408: facade  # fence
  1409: facade  # gate
  1410: facade  # ceiling
  1411: facade  # facade_ledge
  1412: pole_trunk  # column - building column: a thick vertical pole
  1413: ignore  # mailbox - street furniture
  1414: facade  # handrail - handrail: linear, part of the building
  1415: ground  # stairs_landing - walkable
  1416: facade  # awning
  1417: facade  # wall_parapet
  1500: ignore  # human - humans: not terrain
  1501: ignore  # vehicle - vehicles: not terrain
  1502: ignore  # sedan - vehicle
  1503: ignore  # pickup - vehicle
  1504: ignore  # station_wagon - vehicle
  1505: ignore  # suv - vehicle
  1506: ignore  # trailer - vehicle
  1600: ground  # rock - rock outcrop
  1601: wire  # concertina_wire - concertina wire
  1602: ground  # depression
  1700: ignore  # porto_john - portable toilet: object
  1701: ignore  # canopy - canopy: man-made roof, not a facade
  9999: ignore  # legacy - legacy label, no class
)yaml"},
    {"rellis-structure", "rellis_structure.yaml", R"yaml(# sylva label grouping: RELLIS-3D ids -> structure classes (scatter / linear / surface)
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id of rellis_ontology.yaml appears below, mapped to a class or to "ignore".
name: rellis-structure
source: rellis
classes:
  - {name: scatter, color: [0, 200, 0]}  # BGR
  - {name: linear, color: [0, 0, 255]}  # BGR
  - {name: surface, color: [200, 120, 60]}  # BGR
map:
  0: ignore  # void - unlabelled
  1: surface  # dirt
  3: scatter  # grass
  4: scatter  # tree - RELLIS labels whole trees (trunks are not separate): foliage dominates
  5: linear  # pole
  6: surface  # water - water surface
  7: ignore  # sky - no lidar returns
  8: ignore  # vehicle - not terrain
  9: ignore  # object - unspecified object
  10: surface  # asphalt
  12: surface  # building
  15: linear  # log - fallen trunk
  17: ignore  # person - not terrain
  18: surface  # fence - fences are grouped with walls, as for Oakland
  19: scatter  # bush
  23: surface  # concrete
  27: surface  # barrier - vertical barrier
  31: surface  # puddle
  33: surface  # mud
  34: surface  # rubble - rough ground
)yaml"},
    {"rellis-munoz", "rellis_munoz.yaml", R"yaml(# sylva label grouping: RELLIS-3D ids -> the five classes of Munoz et al. 2009
# Our own file (not third-party data). Schema: docs/formats.md "## Label groupings".
# Every id of rellis_ontology.yaml appears below, mapped to a class or to "ignore".
# RELLIS has no wire class: "wire" is kept so the class list matches oakland-munoz, and no id maps to it.
name: rellis-munoz
source: rellis
classes:
  - {name: vegetation, color: [0, 200, 0]}  # BGR
  - {name: wire, color: [0, 255, 255]}  # BGR
  - {name: pole_trunk, color: [0, 0, 255]}  # BGR
  - {name: ground, color: [60, 110, 150]}  # BGR
  - {name: facade, color: [200, 120, 60]}  # BGR
map:
  0: ignore  # void - unlabelled
  1: ground  # dirt
  3: vegetation  # grass
  4: vegetation  # tree - RELLIS labels whole trees (trunks are not separate): foliage dominates
  5: pole_trunk  # pole
  6: ground  # water - water surface
  7: ignore  # sky - no lidar returns
  8: ignore  # vehicle - not terrain
  9: ignore  # object - unspecified object
  10: ground  # asphalt
  12: facade  # building
  15: pole_trunk  # log - fallen trunk
  17: ignore  # person - not terrain
  18: facade  # fence - fences are grouped with walls, as for Oakland
  19: vegetation  # bush
  23: ground  # concrete
  27: facade  # barrier - vertical barrier
  31: ground  # puddle
  33: ground  # mud
  34: ground  # rubble - rough ground
)yaml"},
    {"rellis-vegetation", "rellis_vegetation.yaml", R"yaml(# sylva label grouping: RELLIS-3D ids -> vegetation / other (the fusion classifier, ch. 4)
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
)yaml"},
    {"semantickitti-vegetation", "semantickitti_vegetation.yaml", R"yaml(# sylva label grouping: SemanticKITTI ids -> vegetation / other (the fusion classifier, ch. 4)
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
)yaml"},
    {"sim-terrain", "sim_terrain.yaml", R"yaml(# sylva label grouping: simulator ids (ontology.csv) -> the six terrain classes of ch. 9 + other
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
)yaml"},
    {"rellis-terrain", "rellis_terrain.yaml", R"yaml(# sylva label grouping: RELLIS-3D ids -> the six terrain classes of ch. 9 + other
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
)yaml"},
    {"semantickitti-terrain", "semantickitti_terrain.yaml", R"yaml(# sylva label grouping: SemanticKITTI ids -> the six terrain classes of ch. 9 + other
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
)yaml"},
    {"camvid-terrain", "camvid_terrain.yaml", R"yaml(# sylva label grouping: CamVid 11-class ids -> the six terrain classes of ch. 9 + other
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
)yaml"},
};
const int kBuiltinGroupingCount = 10;

}  // namespace sylva::io::detail
