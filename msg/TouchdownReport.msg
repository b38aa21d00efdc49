# Touchdown outcome measured from physics contacts (simulation) or the landing detector.
uint8 LANDED=0
uint8 MISSED=1
uint8 BOUNCED=2
uint8 TIPPED=3
uint8 TIMEOUT=4
uint8 ABORTED=5
uint8 CRASHED=6
uint8 TARGET_LOST=7
uint8 WINDOW_MISSED=8
uint8 ERROR=9
uint8 SLID=10
uint8 UNSAFE=11

std_msgs/Header header
uint8 outcome
string outcome_name
bool success
float64 landing_time          # [s] landing command to first deck contact
float64 desired_pitch         # [rad] phi_opt of the final plan
float64 quad_pitch            # [rad] at first contact
float64 deck_pitch            # [rad] at first contact
float64 pitch_error           # [rad] |quad pitch - deck pitch|
float64 normal_speed          # [m/s] relative, along the deck normal
float64 tangential_speed      # [m/s] relative, in the deck plane
float64 offset                # [m] from the deck centre
float64 footprint_margin      # [m] the gear outline inside the deck's edges (negative: over)
string reason
