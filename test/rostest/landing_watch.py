"""What a rostest watches of one landing through the graph: the supervisor's phases with
their reasons, the touchdown report, message counts per topic in sim time (for rates),
the real-time factor the world reports, and the resident memory of every node."""
from __future__ import annotations

import os
import time
import xmlrpc.client

import rosgraph
import rosnode
import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import CameraInfo
from std_msgs.msg import Header

from coop_landing.msg import (
    FlightStatus,
    RatesThrust,
    SupervisorStatus,
    TagDetectionArray,
    TouchdownReport,
)


def pss_and_rss_mb(pid: int) -> tuple[float, float]:
    """(proportional, resident) set size of a process [MB] from /proc."""
    pss = rss = 0.0
    with open(f"/proc/{pid}/smaps_rollup") as f:
        for line in f:
            if line.startswith("Pss:"):
                pss = int(line.split()[1]) / 1024
            elif line.startswith("Rss:"):
                rss = int(line.split()[1]) / 1024
    return pss, rss


class LandingWatch:
    def __init__(self, count_images: bool = True) -> None:
        self.phases: list[tuple[float, str, str]] = []
        self.report: TouchdownReport | None = None
        self.command: float | None = None
        self.stamps: dict[str, list[float]] = {"setpoints": [], "images": [], "detections": []}
        self.rtf: float | None = None        # sim_world's, since its start
        self._wall: dict[str, tuple[float, float]] = {}   # event -> (sim, wall) on arrival
        self.memory_peak = (0.0, 0.0)
        self.status: SupervisorStatus | None = None
        self.forwarded: list[tuple[float, int]] = []
        self._subs = [
            rospy.Subscriber("/drone/supervisor/status", SupervisorStatus, self._status,
                             queue_size=50),
            rospy.Subscriber("/sim/touchdown", TouchdownReport, self._report, queue_size=1),
            rospy.Subscriber("/drone/landing_command", Header, self._command, queue_size=1),
            rospy.Subscriber("/drone/mavros/setpoint_raw/rates_thrust", RatesThrust,
                             self._stamp("setpoints"), queue_size=200, tcp_nodelay=True),
            rospy.Subscriber("/drone/tag_detections", TagDetectionArray,
                             self._stamp("detections"), queue_size=100),
            rospy.Subscriber("/sim/sim_world/diagnostics", DiagnosticArray, self._diag,
                             queue_size=1),
            rospy.Subscriber("/drone/mavros/state", FlightStatus, self._flight, queue_size=20),
        ]
        if count_images:      # camera_info comes with every image, with its stamp
            self._subs.append(rospy.Subscriber("/drone/camera/camera_info", CameraInfo,
                                               self._stamp("images"), queue_size=100))

    def _status(self, msg) -> None:
        self.status = msg
        if not self.phases or self.phases[-1][1] != msg.phase_name:
            self.phases.append((msg.header.stamp.to_sec(), msg.phase_name, msg.reason))

    def _flight(self, msg) -> None:
        self.forwarded.append((msg.header.stamp.to_sec(), msg.setpoints))

    def forwarded_rate(self, t0: float, t1: float) -> float:
        """Setpoints the bridge forwarded to the FC per second of sim time in [t0, t1]
        (from its cumulative count, sampled at 20 Hz)."""
        inside = [(t, n) for t, n in self.forwarded if t0 <= t <= t1]
        (ta, na), (tb, nb) = inside[0], inside[-1]
        return (nb - na) / (tb - ta)

    def _report(self, msg) -> None:
        self._wall.setdefault("report", (msg.header.stamp.to_sec(), time.monotonic()))
        self.report = msg

    def _command(self, msg) -> None:
        self._wall.setdefault("command", (msg.stamp.to_sec(), time.monotonic()))
        self.command = msg.stamp.to_sec()

    def landing_rtf(self) -> float | None:
        """Real-time factor from the landing command to the touchdown report: sim seconds
        over wall seconds between their arrivals here (the start-up is not in it)."""
        if "command" not in self._wall or "report" not in self._wall:
            return None
        (s0, w0), (s1, w1) = self._wall["command"], self._wall["report"]
        return (s1 - s0) / max(w1 - w0, 1e-9)

    def _diag(self, msg) -> None:
        for kv in msg.status[0].values:
            if kv.key == "real_time_factor":
                self.rtf = float(kv.value)

    def _stamp(self, name: str):
        return lambda msg: self.stamps[name].append(msg.header.stamp.to_sec())

    def rate(self, name: str, t0: float, t1: float) -> float:
        """Messages per second of sim time between t0 and t1."""
        n = sum(1 for t in self.stamps[name] if t0 <= t <= t1)
        return n / (t1 - t0)

    def sample_memory(self) -> None:
        """Sum of PSS and RSS over every node of the graph, keeping the peak."""
        master = rosgraph.Master("/landing_watch")
        own = os.getpid()
        pss = rss = 0.0
        for name in rosnode.get_node_names():
            try:
                uri = rosnode.get_api_uri(master, name)
                pid = xmlrpc.client.ServerProxy(uri).getPid("/landing_watch")[2]
                if pid == own:
                    continue
                a, b = pss_and_rss_mb(int(pid))
            except (OSError, TypeError, ValueError, xmlrpc.client.Error):
                continue
            pss, rss = pss + a, rss + b
        if rss > self.memory_peak[1]:
            self.memory_peak = (pss, rss)

    def describe(self) -> str:
        phases = "; ".join(f"{t:.2f} {p}: {r}" for t, p, r in self.phases)
        report = (f"{self.report.outcome_name} ({self.report.reason})" if self.report
                  else "no touchdown report")
        return f"phases: {phases}; touchdown: {report}; rtf {self.rtf}"
