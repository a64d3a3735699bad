# Off-road with tall grass: bumps and ditches, tall dry grass, bushes, a barbed-wire fence.
name: off-road-tall-grass
terrain: {extent: 80, cell: 0.5, slope: [0.02, -0.01], bumps: {count: 50, height: [0.15, 0.6], radius: [1.5, 5.0]},
          ditches: {count: 2, depth: [0.3, 0.6], width: [0.8, 1.6]}, material: dry_soil}
trail: {width: 2.0, material: dry_soil, wiggle: 1.5}
grass: {cover: 0.6, height: [0.1, 0.3], density: 40, material: green_grass}
tall_grass: {cover: 0.45, height: [0.9, 1.6], density: 6, material: dry_grass}
trees: {count: 8, height: [6, 12], canopy_radius: [1.5, 3.0], density: 3}
bushes: {count: 30, radius: [0.5, 1.5], density: 5}
objects: {fences: 2, barbed_wire: true, rocks: 12, puddles: 3}
placement_radius: 35
sun: {elevation: 35, azimuth: 110}
