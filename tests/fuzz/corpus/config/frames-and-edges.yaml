frame: {pose: [1.0, 2.0, 0.5, 0.0, 0.0, 0.3826834, 0.9238795]}
perception: {flying_pixels: true, veil_angle: 8.0, min_support: 3, min_points_per_voxel: 2}
slice: {edges: true, edge_min_height: 0.05, max_half_width: 0.2, min_points: 50}
report: {images: false}
