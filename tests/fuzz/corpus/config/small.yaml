perception: {crop: false, voxel_size: 0}
capture: {limits: {friction: null, com_height: [0.5, null]}}
