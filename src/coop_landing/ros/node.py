"""What every node shares: start-up (configuration from rosparam, private parameters with
their checks: a bad one makes the node log the key and exit 1), the input guard (malformed
or non-finite messages are dropped, counted and reported on ~diagnostics, never passed on), and
the ROS clock in seconds."""
from __future__ import annotations

import math
import sys
import threading
import warnings
from collections import Counter
from collections.abc import Callable

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import Header

from coop_landing.config import Config, ConfigError
from coop_landing.ros.convert import MessageError
from coop_landing.ros.input_health import InputHealth
from coop_landing.ros.params import load_config_from_rosparam

FAST = {"queue_size": 1, "tcp_nodelay": True}          # 30-100 Hz topics: newest only
IMAGE = {"queue_size": 1, "tcp_nodelay": True, "buff_size": 2 ** 22}   # 640x480 frames


def synchronous_publisher(topic: str, msg_type) -> rospy.Publisher:
    """A publisher that writes to each subscriber's socket in the publishing thread (rospy's
    queue_size=None), for small messages published at hundreds of Hz by a thread that must
    keep time (sim_world's physics loop). rospy's queued publishers hand every message to a
    writer thread per subscriber and yield the GIL to it (`time.sleep(0)`): at /clock's
    120 Hz to a dozen nodes that is thousands of thread switches a second, and the
    publishing thread waits for the GIL after each. The price: a subscriber that stops
    reading stalls the publisher once its socket buffer is full; large messages (images)
    keep a queued publisher."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The publisher should be created with an "
                                "explicit keyword argument 'queue_size'", category=SyntaxWarning)
        return rospy.Publisher(topic, msg_type, queue_size=None, tcp_nodelay=True)


def own_clock() -> Callable[[float], None] | None:
    """For the node that publishes /clock (sim_world): end rospy's own subscription to it,
    which would read every /clock message back into the process that must keep time (a
    receive thread and a timer thread waking at the clock's rate, taking the GIL from the
    physics loop), and return a setter of rospy's time [s] to call instead. None when the
    node is not on sim time. Uses rospy's private sim-time hooks (frozen in Noetic)."""
    import rospy.impl.simtime as simtime
    sub = getattr(simtime, "_clock_sub", None)
    if sub is None:
        return None
    sub.unregister()
    simtime._clock_sub = None
    return lambda t: rospy.rostime._set_rostime(rospy.Time.from_sec(t))


def now() -> float:
    return rospy.Time.now().to_sec()


def lockstep() -> bool:
    """The graph runs in lockstep with the simulated world (`/lockstep`, set by sim.launch):
    the world advances only once the control path has answered (sim/lockstep.py)."""
    return _lockstep


def control_time(stamp: float) -> float:
    """[s] the time a node computes for when it answers an input stamped `stamp`. In
    lockstep it is the stamp itself: the world waits for the answer, so how far the clock
    got meanwhile says only how fast this machine is. In real time (the field) the later of
    the ROS clock and the stamp: the input is a few ms old by the time it is handled."""
    return stamp if _lockstep else max(now(), stamp)


class LockstepAnswer:
    """What a node on the control path tells the lockstep world: it has handled its inputs
    up to a stamp (`/lockstep/answers`, std_msgs/Header: frame_id the participant, stamp
    the newest input handled). Publishes nothing out of lockstep."""

    TOPIC = "/lockstep/answers"

    def __init__(self, participant: str) -> None:
        self.participant = participant
        self.pub = (rospy.Publisher(self.TOPIC, Header, queue_size=10, tcp_nodelay=True)
                    if _lockstep else None)

    def answered(self, stamp: float) -> None:
        if self.pub is not None:
            self.pub.publish(Header(stamp=rospy.Time.from_sec(stamp),
                                    frame_id=self.participant))


def shutting_down() -> bool:
    return rospy.is_shutdown() or rospy.core.is_shutdown_requested()


def quiet_at_shutdown(callback: Callable) -> Callable:
    """The callback, except that a publish to a topic rospy has already closed during the
    node's shutdown ends it silently instead of with a traceback."""
    def call(*args):
        try:
            return callback(*args)
        except rospy.ROSException:
            if not shutting_down():
                raise
            return None
    return call


def timer(period_s: float, callback: Callable) -> rospy.Timer:
    """rospy.Timer calling `callback(event)`, quiet at shutdown."""
    return rospy.Timer(rospy.Duration(period_s), quiet_at_shutdown(callback))


def faults_param():
    """The node's `~faults` parameter ("deck_delay=1.5 radio_loss=0.2", simulation only) as
    a faults.spec.FaultSet; a malformed one ends the start naming it."""
    from coop_landing.faults.spec import FaultError, FaultSet
    try:
        return FaultSet.parse(tuple(param("faults", "", str).split()))
    except FaultError as exc:
        fail_start(f"parameter ~faults: {exc}")
        raise  # unreachable: fail_start exits


def fail_start(message: str) -> None:
    """A node that cannot start: log why (naming the parameter) and exit 1."""
    rospy.logfatal(f"{rospy.get_name()}: {message}")
    sys.exit(1)


_lockstep = False


def start(name: str) -> Config:
    """init_node + the configuration (and the graph's `/lockstep` flag), or exit 1 naming
    the bad key."""
    global _lockstep
    rospy.init_node(name)
    flag = rospy.get_param("/lockstep", False)
    if not isinstance(flag, bool):
        fail_start(f"parameter /lockstep: expected true or false, got {flag!r}")
    _lockstep = flag
    try:
        return load_config_from_rosparam()
    except ConfigError as exc:
        fail_start(f"bad parameters: {exc}")
        raise  # unreachable: fail_start exits


def param(name: str, default, kind: type, check: Callable | None = None, what: str = ""):
    """A private parameter `~name` of type `kind` (int accepted for float), optionally
    checked; exits naming the parameter when it is of the wrong type or fails the check."""
    value = rospy.get_param(f"~{name}", default)
    full = rospy.resolve_name(f"~{name}")
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind is float and not math.isfinite(value)):
        fail_start(f"parameter {full}: expected {kind.__name__}, got {value!r}")
    if check is not None and not check(value):
        fail_start(f"parameter {full}: {value!r} is not {what}")
    return value


def input_expectations(config: Config) -> dict[str, tuple[float, float | None]]:
    """topic -> (the rate it comes at [Hz], how old its stamps may arrive [s]) for the
    inputs the drone's nodes share, from the configuration."""
    odometry = (config.controller.rate_hz, config.supervisor.odometry_too_old_s)
    return {"mavros/odometry": odometry, "platform_estimate": odometry,
            "radio/platform_state": (config.radio.platform_state_rate_hz,
                                     config.radio.link_timeout_s),
            "tag_detections": (config.camera.drone.rate_hz, None)}


class InputGuard:
    """Wraps subscriber callbacks: a MessageError (bad field) drops the message, counts it
    per topic and logs it (throttled). Once a second the node's status - its inputs'
    health (ros/input_health.py: rates, stamp ages, silences, drops; a topic's rate and
    stamp-age limit given to `wrap`), or `level`/`message` if a node sets them, whichever
    is worse - goes to /diagnostics (diagnostic_updater, hardware id the node's namespace)
    and to ~diagnostics, both with the drop counts and the node's own figures (`values`).
    A message is counted when its callback runs: a node whose callback is slower than its
    topic sees (and reports) the rate it keeps up with."""

    def __init__(self, config: Config | None = None,
                 expect: tuple[str, ...] | None = None) -> None:
        """config: the topics of input_expectations(config) (those in `expect` only, when
        given) get their rates and limits."""
        try:
            import diagnostic_updater
        except ImportError:
            fail_start("python module diagnostic_updater missing: run 'make setup' "
                       "(python3-diagnostic-updater)")
        known = {} if config is None else input_expectations(config)
        self.expectations = {t: v for t, v in known.items() if expect is None or t in expect}
        self.dropped: Counter = Counter()
        self.last_reason: dict[str, str] = {}
        self.values: dict[str, str] = {}          # extra figures a node reports
        self.level = DiagnosticStatus.OK          # a node's own verdict, if it has one
        self.message = "running"
        self._verdict: tuple = (DiagnosticStatus.OK, "running", [])
        self.health = InputHealth()
        self._health_lock = threading.Lock()
        self._status = rospy.Publisher("~diagnostics", DiagnosticArray, queue_size=1, latch=True)
        self._updater = diagnostic_updater.Updater()
        self._updater.setHardwareID(rospy.get_namespace().strip("/") or "none")
        self._updater.add("inputs", self._fill)
        timer(1.0, lambda _: self.publish())

    def wrap(self, topic: str, callback: Callable, rate_hz: float | None = None,
             max_age_s: float | None = None) -> Callable:
        """The guarded callback; rate_hz: the rate the topic should come at (a slower or
        silent topic is a warning or an error), max_age_s: how old its stamps may arrive."""
        known = self.expectations.get(topic, (None, None))
        with self._health_lock:
            self.health.expect(topic, rate_hz or known[0], max_age_s or known[1])

        def guarded(msg):
            header = getattr(msg, "header", None)
            stamp = header.stamp.to_sec() if header is not None else None
            with self._health_lock:
                self.health.arrived(topic, now(), stamp)
            try:
                callback(msg)
            except MessageError as exc:
                self.reject(topic, str(exc))
        return quiet_at_shutdown(guarded)

    def reject(self, topic: str, reason: str) -> None:
        self.dropped[topic] += 1
        self.last_reason[topic] = reason
        with self._health_lock:
            self.health.dropped(topic, now())
        rospy.logwarn_throttle(1.0, f"{rospy.get_name()}: dropped a message on {topic}: "
                               f"{reason} ({self.dropped[topic]} so far)")

    def verdict(self) -> tuple[int, str, dict[str, str]]:
        """(level, message, figures): the worse of the inputs' health and the node's own
        level (both messages when both are not OK)."""
        with self._health_lock:
            level, message, health = self.health.verdict(now())
        if self.level > DiagnosticStatus.OK and level > DiagnosticStatus.OK:
            message = f"{self.message}; {message}"
        elif self.level > DiagnosticStatus.OK or level == DiagnosticStatus.OK:
            message = self.message
        figures = {f"dropped {t}": str(n) for t, n in self.dropped.items()}
        figures.update({f"last reason {t}": r for t, r in self.last_reason.items()})
        figures.update(self.values)
        figures.update(health)
        return max(level, self.level), message, figures

    def _fill(self, stat):
        level, message, figures = self._verdict
        stat.summary(level, message)
        for key, value in figures:
            stat.add(key, value)
        return stat

    def publish(self) -> None:
        level, message, figures = self.verdict()
        ordered = sorted(figures.items())
        self._verdict = (level, message, ordered)
        status = DiagnosticStatus(level=level, name=rospy.get_name(), message=message)
        status.values = [KeyValue(key=k, value=v) for k, v in ordered]
        report = DiagnosticArray(status=[status])
        report.header.stamp = rospy.Time.now()
        self._status.publish(report)
        self._updater.force_update()
