# MultiCam hard cases of dissertation 5.5: vegetation beside people (skin, synthetic clothing: red,
# blue, black nylon, olive webbing) and vehicles in green NIR-reflective paint, close to the trail
# so the look-down MultiCam (2-7 m ahead) sees them. Render with
#   sylva synth scene --yaml data/scenes/multicam-hard-materials.yaml --sensors multicam --setup look-down ...
name: multicam-hard-materials
terrain: {extent: 60, cell: 0.5, slope: [0.0, 0.0], bumps: {count: 10, height: [0.05, 0.15], radius: [2, 4]},
          material: dry_soil}
trail: {width: 2.5, material: sand, wiggle: 0.5}
grass: {cover: 0.6, height: [0.06, 0.2], density: 50, material: green_grass}
bushes: {count: 30, radius: [0.4, 1.0], density: 7}
trees: {count: 4, height: [6, 10], canopy_radius: [2.0, 3.0], density: 2.5}
objects: {humans: 40, vehicles: 6, rocks: 4}
placement_radius: 12
sun: {elevation: 45, azimuth: 140}
