# The PyBullet world that stands in for Gazebo.
physics_rate_hz: 240.0            # [Hz] fixed physics step rate
airframe: paper                   # [paper|iris] which airframe below flies
paper:                            # the paper's 1.86 kg, TWR 2.33, 9.5-inch-prop quadrotor
  urdf: quadrotor_paper.urdf      # [file in urdf/] mass, inertia and landing gear
  thrust_to_weight: 2.33          # [-] total max thrust / weight
  arm_length_m: 0.225             # [m] centre to rotor axis
  motor_time_constant_s: 0.03     # [s] first-order motor (thrust) lag
  yaw_torque_ratio_m: 0.016       # [m] rotor drag torque per unit thrust
  rotor_drag_kg_s: [0.25, 0.25, 0.05]  # [kg/s] linear rotor drag per body axis (x, y, z)
  induced_thrust_1_m: 0.01        # [1/m] thrust gain with horizontal speed (k_h's cause)
iris:                             # an Iris-like airframe as in the paper's Gazebo tables
  urdf: quadrotor_iris.urdf       # [file in urdf/] mass, inertia and landing gear
  thrust_to_weight: 1.92          # [-] total max thrust / weight (Gazebo Iris motors)
  arm_length_m: 0.25              # [m] centre to rotor axis
  motor_time_constant_s: 0.02     # [s] first-order motor (thrust) lag
  yaw_torque_ratio_m: 0.06        # [m] rotor drag torque per unit thrust
  rotor_drag_kg_s: [0.2, 0.2, 0.05]    # [kg/s] linear rotor drag per body axis (x, y, z)
  induced_thrust_1_m: 0.01        # [1/m] thrust gain with horizontal speed
deck_height_m: 0.61               # [m] deck surface above level ground (urdf/agv.urdf)
deck_joint_max_torque_nm: 300.0   # [N m] torque the deck servos can apply
flat_length_m: 60.0               # [m] flat ground ahead of the AGV start; rough beyond
flat_half_width_m: 2.5            # [m] half width of the flat lane; rough on both sides
rough_bump_height_m: 0.05         # [m] amplitude of the rough ground's bumps
rough_bump_length_m: 0.6          # [m] wavelength of the rough ground's bumps
# The landing lane itself (sim/road_profile.py): an ISO 8608 road of this class under the
# AGV's wheels (flat: none), the two wheel tracks coherent below this spatial frequency.
lane: flat                        # [flat|A|B|C|D|E] ISO 8608 class (why not B: docs/RESULTS.md)
lane_coherence_cycles_m: 0.3      # [cycles/m] tracks' coherence exp(-n / this)
suspension:                       # the AGV chassis on its wheel springs (sim/suspension.py)
  sprung_mass_kg: 150.0           # [kg] chassis (urdf/agv.urdf base_link)
  pitch_inertia_kg_m2: 14.0       # [kg m^2] about y (urdf/agv.urdf)
  roll_inertia_kg_m2: 9.0         # [kg m^2] about x (urdf/agv.urdf)
  corner_stiffness_n_m: 4800.0    # [N/m] per wheel: heave 1.8 Hz, pitch 2.1 Hz, roll 2.8 Hz
  corner_damping_n_s_m: 300.0     # [N s/m] per wheel: heave damping ratio 0.35
# The deck's servo controller holds the commanded attitude in the world: it subtracts the
# chassis attitude its IMU measured this long ago (its own loop, not the command's
# actuation_delay_s) from the joint setpoints (sim/deck_stabiliser.py); false: joint angles.
deck_stabilised: true             # [bool] the deck compensates the chassis attitude
deck_stabiliser_delay_s: 0.01     # [s] chassis attitude measurement to joint setpoint
chassis_tilt_error_rad: 0.0017    # [rad] the chassis IMU's pitch and roll error, drawn per
                                  # axis per run (0.1 deg): the deck's and its reports'
# How the AGV drives from the landing command on (sim/platform_motion.py).
platform_profile: constant        # [constant|accelerate|stop-and-go] its speed profile
platform_motion:                  # the AGV's own speed controller and the profiles' timing
  accel_m_s2: 0.5                 # [m/s^2] largest acceleration (a heavy UGV)
  brake_m_s2: 1.0                 # [m/s^2] largest deceleration
  speed_time_constant_s: 0.5      # [s] speed loop's first-order lag
  stop_after_s: 1.5               # [s] stop-and-go: the stop begins this long after the command
  stop_duration_s: 3.0            # [s] stop-and-go: setpoint 0 this long (from 1.5 m/s: 1.5 s braking)
gust_std_m_s: 0.0                 # [m/s] wind gust standard deviation (0: calm)
gust_time_constant_s: 1.5         # [s] gust correlation time
# The gear on the deck (Bullet multiplies two bodies' coefficients: the deck carries these,
# the drone 1.0): a deck tilted beyond atan(skid_friction) (26.6 deg at 0.5) cannot hold a
# resting drone. Landed, slid, bounced: config/touchdown.yaml.
skid_friction: 0.5                # [-] Coulomb friction coefficient, skids on the deck
skid_restitution: 0.2             # [-] coefficient of restitution, skids on the deck
# Lockstep (the ROS graph in tests, sim/lockstep.py): the world steps on only once the
# control path has answered. An answer is due this long after its input in sim time
# (rounded to whole physics steps: the FC applies a setpoint exactly then; one odometry
# period at 120 Hz, a companion computer's control latency) ...
lockstep_latency_s: 0.008         # [s] sim time from an input to its answer taking effect
# ... and a participant silent this long in wall time (a killed node) is left behind.
lockstep_grace_s: 2.0             # [s] wall time the world waits for one answer
