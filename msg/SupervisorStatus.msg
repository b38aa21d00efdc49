# Landing supervisor phase and the reason for the last transition.
uint8 IDLE=0
uint8 ACQUIRE=1
uint8 PLAN=2
uint8 APPROACH=3
uint8 COMMIT=4
uint8 TOUCHDOWN=5
uint8 LANDED=6
uint8 ABORT=7
uint8 GO_AROUND=8

std_msgs/Header header
uint8 phase
string phase_name
string reason
uint32 replans
float64 deck_pitch_error   # [rad] |deck pitch - phi_opt| at the last check
float64 time_to_touchdown  # [s] negative when not planned
uint32 go_arounds
bool level_fallback         # a deck that never moved: plans for a level touchdown
bool camera_fixed           # a camera has fixed where the platform is (relative sigma <= acquire_sigma_m): landings are planned
time landing_command        # when the landing began (ACQUIRE), zero before
bool ready                  # the planner is warm and ticking: a landing command is taken now
