# pingpose-agent default configuration. SI units everywhere; the key's suffix names the
# unit (_m metres, _rad radians, _s seconds, _hz hertz, _n newtons, _px pixels).
# Every key is optional: a missing key keeps the built-in default shown here. An unknown
# key, a wrong type or an out-of-range value stops the agent with a message naming the key.
# Override any key from the command line: pingpose-agent --set control.roll.kp=0.8

camera:
  calibration_file: ""            # OpenCV or ROS calibration YAML; "" = default rig (640x480, 48 deg)
  source: sim                     # sim | v4l2:/dev/video0 | gstreamer:PIPELINE | video:FILE | images:DIR
  format: rggb                    # Bayer order of single-channel frames from real sources
  rate_hz: 60                     # camera frame rate = control rate
  spin_wait_us: 1000              # real time: wake this early and spin to the frame time (0: sleep)
  exposure_us: 0                  # v4l2: manual exposure (e.g. 2000); 0 = the camera's own (auto)
  gain: 0                         # v4l2: manual sensor gain, driver units; 0 = the camera's own
  white_balance_k: 0              # v4l2: manual white balance, kelvin; 0 = the camera's own (auto)

pattern:
  file: ""                        # pattern YAML; "" = resources/patterns/default.yaml
  origin_world_m: [0, 0, 1]       # pattern origin in the world (upright, facing +X)

mount:                            # camera on the vehicle (docs/frames.md)
  position_body_m: [0.06, 0, 0] # camera position in the body frame B
  tilt_up_rad: 0.17453292519943295 # optical axis tilted 10 deg upwards

estimator:
  min_confidence: 0.5             # a pose counts as found at this confidence or above
  detector:
    grid_step_px: 4               # scan grid (the paper: balls are >= 3 px in radius)
    colour:                       # HSV thresholds of the ball colour
      hue_min_deg: 6            # lowest hue of a ball pixel
      hue_max_deg: 40           # highest hue of a ball pixel
      min_saturation: 0.6       # lowest saturation of a ball pixel (0..1)
      min_value: 0.18           # lowest value (brightness) of a ball pixel (0..1)
    min_region_pixels: 20       # smallest region (pixels) tested as a ball
    max_region_pixels: 20000    # largest region (pixels) tested as a ball
    min_bbox_px: 5              # smallest bounding box side of a ball region
    max_aspect_ratio: 1.6         # bounding box long side / short side
    rht_iterations: 48            # Randomized Hough Transform triples per region
    rht_tolerance_px: 1         # circle test: contour pixel within this distance of the circle...
    rht_relative_tolerance: 0.08 # ... or this fraction of the radius if larger
    min_circle_support: 0.7     # fraction of contour pixels near the best circle
    min_disc_area_ratio: 0.8      # region pixels over the fitted circle's area: a disc, not a ring or blob
    max_disc_area_ratio: 1.25   # largest region pixels over the fitted circle's area
    max_bbox_fill: 0.9            # a disc fills pi/4 of its bounding box, a square all of it
    centre_method: subpixel       # subpixel | bbox (the paper's bounding-box centre)
    max_regions: 0                # colour regions per frame; 0: no limit
    seed: 1                       # seed of the Randomized Hough Transform
  pose:
    root_policy: robust           # robust (every real root, S decides) | paper (largest root)
    refine: true                  # Gauss-Newton on all four markers
    refine_iterations: 6        # Gauss-Newton iterations at most
    sigma_px: 14                  # confidence = exp(-eps^2 / sigma^2)
    try_other_assignments: true   # try other marker assignments when the reprojection error is large
    reassign_above_px: 8          # reprojection error above which other assignments are tried
  selection:                      # which four of the circular candidates are the pattern
    mode: geometry                # geometry (all 4-subsets scored by the pose) | paper (four largest)
    centre_noise_px: 0.06         # centre noise of the confidence model (docs/estimator-math.md)
    max_position_error_m: 0.05    # confidence ~ P(position within this), conditioning term
    radius_noise: 0.03            # relative std dev of a ball's radius (+0.1 px); pruning: 4x + 0.25 px
    prune_above_candidates: 8     # more candidates: subsets pruned by the balls' ranges
    max_subsets: 1000             # 4-subsets solved per frame at most, most size-consistent first

filter:                           # constant-velocity Kalman filter between estimator and controller
  enabled: true                 # false: differenced, low-passed pose instead
  accel_noise_m_s2: 3             # process noise (white acceleration), per axis
  yaw_accel_noise_rad_s2: 3     # process noise of the yaw (white angular acceleration)
  position_noise_m: 0.006         # measurement noise of the estimate, per axis
  yaw_noise_rad: 0.006          # measurement noise of the estimated yaw
  gate_sigma: 5                   # estimates beyond this many sigma are refused (ambiguity flips)
  max_refused: 3                  # refusals in a row before the filter restarts from the estimates
  max_gap_s: 0.5                  # no estimate this long: restart on the next one

control:                          # the paper's four PID loops
  roll:                           # lateral y error (yaw-aligned frame) -> roll angle, rad per m
    kp: 1                       # proportional gain
    ki: 0.4                     # integral gain
    kd: 0.6                     # derivative gain (on the measurement)
    integral_limit: 0.1         # bound of |integral term|, in output units
    derivative_cutoff_hz: 2     # low-pass of the derivative term; 0: unfiltered
  pitch:                          # forward x error -> pitch angle, rad per m
    kp: 1                       # proportional gain
    ki: 0.4                     # integral gain
    kd: 0.6                     # derivative gain (on the measurement)
    integral_limit: 0.1         # bound of |integral term|, in output units
    derivative_cutoff_hz: 2     # low-pass of the derivative term; 0: unfiltered
  yaw:                            # yaw error -> yaw rate, rad/s per rad
    kp: 2.5                     # proportional gain
    ki: 0.2                     # integral gain
    kd: 0                       # derivative gain (on the measurement)
    integral_limit: 0.3         # bound of |integral term|, in output units
    derivative_cutoff_hz: 0     # low-pass of the derivative term; 0: unfiltered
  thrust:                         # height error -> thrust on top of the hover feed-forward, N per m
    kp: 6                       # proportional gain
    ki: 3                       # integral gain
    kd: 3.5                     # derivative gain (on the measurement)
    integral_limit: 2           # bound of |integral term|, in output units
    derivative_cutoff_hz: 2     # low-pass of the derivative term; 0: unfiltered
  mass_kg: 0.57                   # hover feed-forward = mass * gravity
  gravity_m_s2: 9.81            # gravity of the hover feed-forward
  max_tilt_rad: 0.35            # roll and pitch commands clipped to +-this
  max_yaw_rate_rad_s: 1         # yaw rate command clipped to +-this
  thrust_min_n: 1               # least total thrust commanded in flight
  thrust_max_n: 11              # most total thrust commanded
  min_tilt_compensation_cos: 0.7 # thrust divided by cos(tilt), the cosine at least this

flight:                           # flight manager: states, setpoint motion, failsafes
  min_confidence: 0.5           # a pose counts as good for flying at this confidence or above
  pose_timeout_s: 0.5             # no pose this long while flying -> pose-loss failsafe
  pose_coast_s: 0.1             # pose gap: hold the last command this long, then level at trim
  pose_recover_s: 0.2           # good pose this long in pose failsafe -> controlled landing
  link_timeout_s: 2               # ground station silent this long while flying -> hold
  link_hold_s: 5                  # ... then land
  takeoff_rate_m_s: 0.4         # climb rate of the take-off set-point
  landing_rate_m_s: 0.3         # descent rate of the landing set-point
  setpoint_speed_xy_m_s: 0.5    # horizontal slew speed of the set-point
  setpoint_yaw_rate_rad_s: 0.8  # slew rate of the set-point's yaw
  yaw_towards_pattern: false      # true: the heading keeps facing the pattern (set-point yaw ignored)
  takeoff_tolerance_m: 0.05     # take-off done within this of its height
  takeoff_timeout_s: 15           # height not reached in this time: land (or motors off on the floor)
  airborne_height_m: 0.1          # above the take-off height by this counts as airborne (failsafes)
  min_takeoff_height_m: 0.2     # lowest take-off height and set-point z
  max_height_m: 2.5             # highest take-off height and set-point z
  idle_thrust_n: 0.5            # thrust when armed on the ground
  landing_push_below_m: 0.1     # landing: the set-point descends to this below the take-off height
  touchdown_height_margin_m: 0.04 # touchdown: estimated height within this of the take-off height...
  touchdown_speed_m_s: 0.1      # ... and vertical speed below this...
  touchdown_time_s: 0.3         # ... for this long
  velocity_filter_hz: 5           # filter off: low-pass of the state estimate's differenced position
  failsafe_touchdown_speed_m_s: 0.7 # failsafe without accelerometer: planned touchdown speed
  failsafe_descent_speed_m_s: 0.35 # with the vehicle's accelerometer: held descent rate
  failsafe_descent_gain_1_s: 3    # thrust = trim + mass * gain * (rate error); also in pose gaps
  trim_filter_tau_s: 2          # low-pass of the thrust trim used by the failsafe descent
  failsafe_min_descent_accel_m_s2: 0.05 # least downward acceleration of the failsafe descent
  failsafe_time_margin: 2       # motors cut after this times the planned descent time + 1 s...
  failsafe_max_descent_s: 15    # ... at most after this
  nominal_dt_s: 0.016666666666666666 # expected time between frames (1 / camera.rate_hz)
  max_dt_s: 0.2                 # longest time between frames still used for control
  envelope:                       # refuse set-points and landings that lose the pattern (docs/envelope.md)
    enabled: true               # false: every set-point and landing is taken
    margin_px: 15                 # every ball's disc this far inside the image
    tilt_margin_rad: 0.02         # ... also at +-this roll and pitch
    move_tilt_rad: 0.12           # moving: balls inside the image at +-this tilt into the move
    max_distance_m: 2.5           # the estimator's operating range (camera to the balls)
    position_tolerance_m: 0.1     # a set-point also in view with the vehicle this far off in x, y
    vertical_tolerance_m: 0.1     # ... and this far off in z (9 cm undershoot after a descent)
    path_step_m: 0.05             # sampling of the way to a set-point

vehicle:
  type: sim                       # sim | none (estimate only) | mavlink (PX4, ArduPilot)
  mavlink:                        # a flight controller over MAVLink 2 (docs/mavlink.md)
    url: udp-listen:0.0.0.0:14540 # serial:/dev/ttyACM0:921600 | udp-listen:HOST:PORT | udp:HOST:PORT
    system_id: 1                  # own ids: the autopilot's system, the onboard computer
    component_id: 191           # own MAVLink component id
    target_system: 0              # 0: the first autopilot heard
    target_component: 1         # the autopilot's component id
    autopilot: auto               # auto | px4 | ardupilot (must match its heartbeat)
    control: attitude             # attitude (the agent's PIDs) | position (the autopilot's EKF)
    signing_key: ""               # 64 hex characters: MAVLink 2 signing; empty: unsigned
    signing_link_id: 0          # MAVLink 2 signing link id
    hover_thrust: 0.5             # normalised thrust that holds the weight (PX4 MPC_THR_HOVER)
    heartbeat_timeout_s: 1.5      # autopilot silent this long: link lost
    stream_before_mode_s: 1.2     # set-points before asking for OFFBOARD (PX4: > 1 s)
    command_timeout_s: 0.5        # COMMAND_LONG resent when unanswered this long
    command_retries: 3          # resends of an unanswered COMMAND_LONG
    vision_delay_s: 0             # added to vision pose stamps (position control)

agent:
  clock: lockstep                 # lockstep (as fast as the CPU allows) | realtime
  realtime:                       # the loop thread with clock realtime (docs/realtime.md)
    priority: 0                   # SCHED_FIFO priority 1..99 (CAP_SYS_NICE or RLIMIT_RTPRIO); 0: normal
    lock_memory: false            # mlockall(MCL_CURRENT | MCL_FUTURE) (CAP_IPC_LOCK or RLIMIT_MEMLOCK)
    cpus: []                      # CPUs the loop thread may run on, e.g. [1]; empty: any
    prefault_stack_kb: 256        # stack touched once before the loop; 0: none
    required: false               # true: a setting that cannot be applied stops the agent

sim:                              # the built-in simulator
  seed: 1                         # wind, camera noise
  start_position_world_m: [1.6, 0, 0.05] # vehicle start position in the world frame W
  start_yaw_rad: 3.141592653589793 # vehicle start heading (pi: facing the pattern)
  latency_frames: 1               # frames between exposure and delivery
  exposure_s: 0.004               # shutter time (motion blur)
  vehicle:                        # close to the AscTec Hummingbird
    mass_kg: 0.57               # vehicle mass
    inertia_kg_m2: [0.007, 0.007, 0.012] # principal moments of inertia
    gravity_m_s2: 9.81          # gravity
    arm_length_m: 0.17          # rotor arm length
    yaw_torque_per_thrust_m: 0.016 # yaw torque per newton of rotor thrust
    thrust_to_weight: 2.5       # maximum thrust over weight
    motor_tau_up_s: 0.0125      # motor time constant, speeding up
    motor_tau_down_s: 0.025     # motor time constant, slowing down
    drag_body_n_s_m: [0.2, 0.2, 0.1] # linear drag per body axis
    attitude_kp_1_s2: 3000      # emulated attitude loop: angle gain
    attitude_kd_1_s: 130        # emulated attitude loop: rate damping
    yaw_rate_k_1_s: 20          # emulated yaw-rate loop gain
    max_angle_command_rad: 0.8  # roll and pitch commands clipped to +-this
    gear_height_m: 0.05         # landing gear height (ground contact)
    crash_touchdown_speed_m_s: 1 # touchdown faster than this is a crash
    crash_tilt_rad: 1.0471975511965976 # tilt beyond this is a crash
    integration_rate_hz: 1000   # dynamics integration rate
  wind:
    mean_world_m_s: [0, 0, 0]   # mean wind in the world frame W
    turbulence_sigma_m_s: [0.3, 0.3, 0.3] # Gauss-Markov turbulence, per axis
    turbulence_tau_s: 2         # turbulence correlation time
    gust_rate_hz: 0.1           # gusts per second on average
    gust_max_m_s: 1             # strongest gust
    gust_min_duration_s: 1      # shortest gust
    gust_max_duration_s: 2      # longest gust
    gust_horizontal_only: true  # gusts in x and y only
  render:
    format: rggb                # Bayer order of the rendered mosaic
    ball_bgr: [0.02, 0.3, 0.95] # ball colour (linear BGR, 0..1)
    board_bgr: [0.03, 0.03, 0.03] # board colour (linear BGR, 0..1)
    board_margin_m: 0.08        # board edge beyond the outer balls
    light_dir_pattern: [-0.5, 0.1, 0.86] # light direction in the pattern frame
    ambient: 0.35               # ambient light share
    diffuse: 0.65               # diffuse light share
    exposure_scale: 1           # global brightness
    background: true            # render the cluttered room behind the pattern
    background_seed: 1          # seed of the room's clutter
    wall_distance_m: 1.5        # distance of the wall behind the pattern
    floor_distance_m: 1         # distance of the floor below the pattern origin
    motion_blur_samples: 3      # samples over the exposure time (1: no blur)
    edge_supersampling: 4       # n x n samples per pixel on a sphere's edge
    noise: true                 # sensor noise on
    read_noise_dn: 1.5          # read noise
    shot_noise_gain_e_per_dn: 8 # shot noise: electrons per digital number
  autopilot:                      # the simulated vehicle behind MAVLink (vehicle.type mavlink)
    type: none                    # none | px4 | ardupilot
    heading_offset_rad: 0.3       # its north from W's +X (a compass heading)
    hover_thrust: 0.5             # normalised thrust that holds the weight
    refuse_arm_reason: ""         # non-empty: it refuses to arm with this text

link:                             # the ground-station link (protocol/PROTOCOL.md)
  listen: 0.0.0.0:14650           # HOST:PORT the agent listens on
  key_file: ""                    # "" = $XDG_CONFIG_HOME/pingpose/link.key (created 0600)
  thumbnail_rate_hz: 10           # camera thumbnails to ground stations; 0 = off
  thumbnail_width_px: 160       # thumbnail width
  thumbnail_height_px: 120      # thumbnail height
  jpeg_quality: 70              # JPEG quality of thumbnails (1..100)
  flight_volume:                  # setpoints outside this box (world, m) are rejected
    x_min_m: 0.3                # flight volume: smallest x
    x_max_m: 5                  # flight volume: largest x
    y_min_m: -3                 # flight volume: smallest y
    y_max_m: 3                  # flight volume: largest y
    z_min_m: 0                  # flight volume: smallest z
    z_max_m: 3                  # flight volume: largest z
  gain_max: 1000                  # kp, ki, kd above this are rejected
