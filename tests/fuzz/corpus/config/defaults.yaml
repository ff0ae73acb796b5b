# footholds configuration: every key is optional; these are the defaults.
# Lengths in metres, angles in degrees.

frame:                   # the cloud's frame (at most one of pose, up, level; null = not given)
  pose: null             # [x, y, z, qx, qy, qz, qw]: the cloud's frame in the z-up world
                         # (world = R p + t); the sensor is at (x, y, z) unless --sensor-origin
  up: null               # [x, y, z]: the up direction in the cloud's frame (e.g. from an IMU);
                         # the world is the cloud's frame rotated to make it +z
  level: false           # level the cloud by its dominant plane (sample consensus)
                         # with none of these, a PCD VIEWPOINT other than the identity is the pose

perception:              # filtering of the recorded cloud (PCL)
  crop: true             # crop to the region that matters (false: use the whole cloud)
  crop_radius: 4.0       # keep points up to this far ahead of the CoM along the push
  crop_behind: 0.5       # ... and this far behind it
  crop_margin: 0.05      # the corridor reaches this far beyond the sliced region
  crop_depth: 3.0        # keep points down to this far below the CoM (and none above it)
  voxel_size: 0.02       # voxel-grid leaf; 0 turns the voxel grid off
  outlier_neighbors: 20  # statistical outlier removal: neighbours (mean K); 0 turns it off
  outlier_stddev: 2.0    # ... and the standard-deviation multiplier
  drop_zero_points: true # returns at exactly (0, 0, 0) of the cloud's frame are invalid markers
  flying_pixels: true    # organized clouds (HEIGHT > 1): drop mixed pixels at depth edges,
                         # low-signal haze and isolated returns, from the image neighbours
  veil_angle: 6.0        # ... a neighbour this close (deg) to the line of sight is a depth jump
  min_support: 2         # ... a pixel needs this many of its 4 neighbours on its own surface
  min_points_per_voxel: 1  # voxel-grid leaves with fewer points are dropped (sparse haze)

octomap:                 # fusion into an OctoMap
  resolution: 0.02       # voxel edge
  max_range: 6.0         # rays longer than this are truncated; 0 or less: unlimited
  ray_casting: true      # carve free space from --sensor-origin (occupied-only without one)
  prob_hit: 0.7          # sensor model: occupancy probability of a hit
  prob_miss: 0.4         # ... and of a ray passing through
  clamping_min: 0.1192   # log-odds clamping thresholds (as probabilities)
  clamping_max: 0.971

slice:                   # the height profile along the push plane
  half_width: 0.05       # strip half-width across the plane
  step: 0.02             # sample spacing along the plane
  max_gap: 0.06          # longer stretches with nothing occupied split the profile
  edges: true            # place steps and surface ends from the points (below the bin size)
  edge_min_height: 0.04  # a height change at least this large is a step (a vertical riser)
  max_half_width: 0.25   # sparse clouds: the strip is widened (doubled) up to this half-width
  min_points: 200        # ... while it holds fewer points than this

terrain:                 # polygonal terrain from the profile (CGAL)
  tolerance: 0.01        # maximum deviation of every sample from its polyline

capture:                 # the capture-point solver
  method: exact          # exact (closed form) or shooting (the paper's Algorithms 1-3)
  resolution: 0.01       # candidate grid spacing along the push
  gravity: 9.81          # m/s^2
  limits:                # the default robot profile: a human-sized biped. null = unchecked
    com_height: [0.6, 1.1]   # CoM height above the foothold at rest (paper eq. (12))
    leg_length: [0.3, 1.3]   # CoM-foothold distance at touchdown and at rest
    leg_force_g: [0.0, 3.0]  # leg force along the motion, in units of body weight
    friction: 0.8            # friction coefficient of the foothold
    max_slope: 30.0          # steepest foothold segment, degrees
    edge_margin: 0.03        # least distance from the foothold to its segment's ends
    clearance: 0.3           # least height of the CoM path above the terrain
  shooting:              # used by method: shooting
    dt: 0.001                # RK4 step, s
    position_tolerance: 0.001
    velocity_tolerance: 0.001
    horizon: 5.0             # s
    max_iterations: 60
    com_height_search: [0.01, 10.0]  # searched when no com_height limit is set

report:                  # report.png, the side view
  width: 1280
  height: 720
  images: true           # false: no report.png / topdown.png, footholds.json only (--no-images)
