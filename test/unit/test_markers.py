"""rviz markers: an abort clears the plan's markers once (the planner node), a new landing
draws again."""
import threading
from types import SimpleNamespace

from visualization_msgs.msg import Marker

from coop_landing.msg import SupervisorStatus
from coop_landing.ros import markers
from coop_landing.ros.planner import PlannerNode


def test_clear_markers_is_one_delete_all():
    out = markers.clear_markers()
    assert [m.action for m in out.markers] == [Marker.DELETEALL]


def test_the_planner_clears_its_markers_once_per_abort():
    sent = []
    node = PlannerNode.__new__(PlannerNode)
    node.markers_cleared = False
    node.lock = threading.Lock()
    node.pub_markers = SimpleNamespace(publish=sent.append)
    for phase in (SupervisorStatus.APPROACH, SupervisorStatus.ABORT, SupervisorStatus.ABORT,
                  SupervisorStatus.IDLE, SupervisorStatus.ACQUIRE, SupervisorStatus.ABORT):
        node.clear_markers_on_abort(SimpleNamespace(phase=phase))
    assert len(sent) == 2
    assert all(m.markers[0].action == Marker.DELETEALL for m in sent)
