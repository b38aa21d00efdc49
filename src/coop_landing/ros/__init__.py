"""ROS side: node classes and message conversions. The only package importing rospy."""
