# Campus: asphalt road, buildings, walls, lawns, a few trees, people, cars, lamp poles.
name: campus
terrain: {extent: 80, cell: 1.0, material: green_grass}
trail: {width: 6.0, material: asphalt, wiggle: 0.0}
grass: {cover: 0.8, height: [0.04, 0.08], density: 60, material: green_grass}
trees: {count: 10, height: [6, 12], canopy_radius: [2.0, 3.5], density: 3}
bushes: {count: 14, radius: [0.5, 1.0], density: 8}
objects: {buildings: 5, walls: 3, fences: 1, poles: 4, humans: 4, vehicles: 3, puddles: 1}
placement_radius: 35
sun: {elevation: 55, azimuth: 150}
