# The flight controller's state as the MAVLink bridge sees it (mavros' State).
std_msgs/Header header
bool connected        # a HEARTBEAT within the last 3 s
bool armed
bool offboard         # in OFFBOARD mode
bool holding          # AUTO.LOITER (offboard failsafe)
bool landing          # AUTO.LAND
bool landed           # MAV_LANDED_STATE_ON_GROUND
string mode           # the mode's name
uint32 setpoints      # setpoints forwarded so far
uint32 rejected       # setpoints or telemetry rejected (non-finite, wrong system id)
