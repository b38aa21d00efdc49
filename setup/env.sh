# Source this file (bash) to get the package's environment: the venv, the catkin devel
# space, and ROS logs and test results kept inside the checkout.
#   source setup/env.sh
_coop_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ -f /opt/ros/noetic/setup.bash ]; then source /opt/ros/noetic/setup.bash; fi
export VIRTUAL_ENV="$_coop_root/.build/venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
if [ -f "$_coop_root/.build/ws/devel/setup.bash" ]; then
  source "$_coop_root/.build/ws/devel/setup.bash"
fi
export ROS_HOME="${ROS_HOME:-$_coop_root/.build/ros_home}"
export ROS_TEST_RESULTS_DIR="$_coop_root/.build/test_results"
export MPLBACKEND=Agg
unset _coop_root
