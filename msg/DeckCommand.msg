# Command to the deck from the drone side (over the radio link).
uint8 MODE_LEVEL=0     # hold the deck level
uint8 MODE_SERVO=1     # Eq. 24 visual servo: keep the tag centred for the drone camera
uint8 MODE_TRACK=2     # drive to pitch_target by needed_by, within rate limit and delay

std_msgs/Header header
uint8 mode
float64 pitch_target   # [rad]
float64 roll_target    # [rad]
time needed_by         # touchdown time the target must be held at
uint32 plan_sequence   # LandingPlan.sequence this command belongs to
bool touchdown         # the plan ends on the deck at needed_by (false: a hold, a go-around)
