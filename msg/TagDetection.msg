# One AprilTag detection in a camera image. Pose of the tag in the camera optical frame.
int32 id
string family
uint8 hamming
float32 decision_margin
float64[8] corners     # [px] (u, v) x 4: lb, rb, rt, lt as the detector orders them
geometry_msgs/PoseWithCovariance pose   # [m] tag centre in the camera frame
