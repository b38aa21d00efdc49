# Two-stage planner: stage one is Eq. 2 (CasADi + IPOPT), stage two min-jerk primitives.
v_max_m_s: 5.0            # [m/s] speed limit over the horizon, Eq. 2f
a_max_m_s2: 5.0           # [m/s^2] acceleration-norm limit over the horizon, Eq. 2g
w_a: 0.005                # [s^3/m^2] acceleration weight w_a of the Lagrangian, Eq. 1
w_j: 0.002               # [s^5/m^2] jerk weight w_j of the Lagrangian, Eq. 1
w_T: 1.0                  # [1/s] time weight w_T of Eq. 2a
n_intervals: 30           # [-] collocation intervals of the stage-one transcription
terminal_hold_s: 0.3      # [s] zero jerk this long before touchdown: the touchdown attitude is held
touchdown_speed_m_s: 0.15 # [m/s] relative descent speed along the deck normal at touchdown
touchdown_brake_max_m_s2: 2.0 # [m/s^2] |relative acceleration along the deck normal| at touchdown (beyond Eq. 2; >= a_max + g: off)
gravity_m_s2: 9.81        # [m/s^2] gravity g in phi = atan2(a_x, a_z + g)
t_f_min_s: 0.3            # [s] shortest landing duration considered
t_f_max_s: 30.0           # [s] longest landing duration considered
replan_period_s: 0.1      # [s] replanning period during the approach
platform_accel_persistence_s: 1.0 # [s] the platform's estimated acceleration is taken to fade over this (guidance/reference.py platform_for_plan)
solver_max_iter: 200      # [-] IPOPT iteration limit
solver_tol: 1.0e-8        # [-] IPOPT convergence tolerance
# Warm replans by real-time iteration (planning/rti.py): a few exact SQP steps from the
# shifted previous solution, IPOPT (above) when they do not reach a KKT point.
rti_enabled: true             # [-] false: every replan by IPOPT
rti_max_sqp_steps: 6          # [-] SQP steps per replan before falling back to IPOPT
rti_max_qp_iterations: 20     # [-] active-set iterations per QP
rti_stationarity_tol: 1.0e-6  # [-] |grad L|_inf <= this * max(1, |lam|_inf) to accept
rti_violation_tol: 1.0e-6     # [m, m/s, ...] largest constraint violation to accept
