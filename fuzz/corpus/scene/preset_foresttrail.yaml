# Forest trail: a sand trail through mixed trees and bushes on bumpy soil.
name: forest-trail
terrain: {extent: 80, cell: 0.5, slope: [0.01, 0.0], bumps: {count: 60, height: [0.1, 0.5], radius: [1.0, 4.0]},
          material: dry_soil}
trail: {width: 2.2, material: sand, wiggle: 2.0}
grass: {cover: 0.45, height: [0.08, 0.25], density: 45, material: green_grass}
trees: {count: 70, height: [7, 16], canopy_radius: [1.8, 3.5], density: 2.5}
bushes: {count: 45, radius: [0.4, 1.3], density: 6}
objects: {humans: 1, rocks: 14, puddles: 2}
placement_radius: 30
sun: {elevation: 50, azimuth: 140}
