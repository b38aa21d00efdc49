# All accepted detections of one image; header copies the image header.
std_msgs/Header header
TagDetection[] detections
uint32 rejected        # detections dropped in this image (wrong id, hamming, implausible)
string reject_reason   # reason for the last rejection, empty if none
