"""The in-process runner's radio: both ends of the emulated link (latency, jitter, loss,
bandwidth: link/radio_transport.py) with their framers and decoders, and the radio_dead
fault (no frame either way from that many seconds after the landing command), as the two
radio_link nodes have it."""
from __future__ import annotations

from coop_landing.config import RadioConfig
from coop_landing.link.radio import FrameDecoder, MessageType, Sender
from coop_landing.link.radio_transport import EmulatedLink, LinkModel


class RadioPair:
    def __init__(self, radio: RadioConfig, seed: int, dead_after_s: float | None) -> None:
        model = LinkModel(radio.latency_s, radio.jitter_s, radio.loss, radio.bandwidth_bps)
        self.downlink = EmulatedLink(model, seed=seed * 2 + 1)    # platform -> drone
        self.uplink = EmulatedLink(model, seed=seed * 2 + 2)      # drone -> platform
        self.drone_tx, self.platform_tx = Sender(), Sender()
        self.drone_rx, self.platform_rx = FrameDecoder(), FrameDecoder()
        self.dead_after_s = dead_after_s
        self.refused: dict[str, int] = {}
        self.t_command: float | None = None

    def alive(self, t: float) -> bool:
        return self.dead_after_s is None or self.t_command is None or \
            t - self.t_command < self.dead_after_s

    def to_drone(self, t: float, kind: MessageType, stamp: float, fields: dict) -> None:
        self._send(self.downlink, self.platform_tx, t, kind, stamp, fields)

    def to_platform(self, t: float, kind: MessageType, stamp: float, fields: dict) -> None:
        self._send(self.uplink, self.drone_tx, t, kind, stamp, fields)

    def _send(self, link, sender, t, kind, stamp, fields) -> None:
        """A frame on the air; one the frame cannot carry (a value beyond its packing) is
        not sent and counted, as the radio_link node refuses it."""
        try:
            link.send(sender.frame(kind, stamp, fields), t)
        except (ValueError, OverflowError):
            self.refused[kind.name] = self.refused.get(kind.name, 0) + 1

    def at_drone(self, t: float) -> list:
        """The messages that reached the drone by t [s]."""
        data = self.downlink.receive(t)
        return self.drone_rx.feed(data if self.alive(t) else b"", t)

    def at_platform(self, t: float) -> list:
        data = self.uplink.receive(t)
        return self.platform_rx.feed(data if self.alive(t) else b"", t)
