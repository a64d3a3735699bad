# Corn field: a dirt track between rows of maize, a utility line, a parked vehicle.
name: corn-field
terrain: {extent: 80, cell: 0.5, slope: [0.0, 0.005], bumps: {count: 15, height: [0.05, 0.15], radius: [2, 5]},
          material: dry_soil}
trail: {width: 3.0, material: dry_soil, wiggle: 0.3}
grass: {cover: 0.15, height: [0.05, 0.15], density: 40, material: green_grass}
corn: {rows: 10, row_spacing: 0.75, plant_spacing: 0.35, height: [1.9, 2.6]}
trees: {count: 3, height: [8, 12], canopy_radius: [2.5, 4.0], density: 2.5}
objects: {poles: 3, vehicles: 1, humans: 1}
placement_radius: 35
sun: {elevation: 40, azimuth: 120}
