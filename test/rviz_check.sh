#!/usr/bin/env bash
# Documented check (docs/RESULTS.md): rviz loads rviz/landing.rviz under Xvfb while
# sim.launch runs; writes a screenshot and rviz's log, fails on an rviz error or crash.
# usage: test/rviz_check.sh OUT.png   (expects setup/env.sh sourced, no ROS master running)
set -uo pipefail
out=${1:?usage: rviz_check.sh OUT.png}
root=$(cd "$(dirname "$0")/.." && pwd)
log=$(mktemp -d)/rviz_check
mkdir -p "$log"
sim= rviz=
roscore > "$log/roscore.log" 2>&1 &
core=$!
trap 'kill $sim $rviz $xvfb $core 2>/dev/null; wait 2>/dev/null' EXIT
Xvfb :91 -screen 0 1280x900x24 > "$log/xvfb.log" 2>&1 &
xvfb=$!
until rosparam set /use_sim_time true 2>/dev/null; do sleep 0.5; done
# rviz first (software OpenGL under Xvfb takes a while), then the landing.
DISPLAY=:91 rviz -d "$root/rviz/landing.rviz" > "$log/rviz.log" 2>&1 &
rviz=$!
until rosnode list 2>/dev/null | grep -q rviz; do sleep 0.5; done
roslaunch coop_landing sim.launch platform_speed:=1.0 time_limit:=30 > "$log/sim.log" 2>&1 &
sim=$!
# Let it draw through the approach, then grab the screen.
timeout 30 bash -c 'until rostopic echo -n 1 /drone/supervisor/status/phase_name 2>/dev/null | grep -q "COMMIT\|TOUCHDOWN\|LANDED"; do sleep 0.5; done'
sleep 1
python - "$out" <<'PY'
import sys
from PIL import ImageGrab
ImageGrab.grab(xdisplay=":91").save(sys.argv[1])
PY
alive=$(kill -0 $rviz 2>/dev/null && echo yes || echo no)
errors=$(grep -c "\[ERROR\]" "$log/rviz.log")
echo "rviz running: $alive; [ERROR] lines in its log: $errors; screenshot: $out; log: $log/rviz.log"
grep "\[ERROR\]\|\[WARN\]" "$log/rviz.log" | head -5
[ "$alive" = yes ] && [ "$errors" -eq 0 ]
