"""A minimal, independent Foxglove WebSocket protocol client for the tests (``websockets``).

It speaks the protocol from its specification (JSON text frames with an ``op``; binary frames
with a one-byte opcode, little-endian integers), not through foxglove-sdk: ``poll()`` reads
what has arrived without blocking, so a test can interleave it with spinning ROS.
"""

from __future__ import annotations

import json
import struct
from contextlib import ExitStack

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01  # server -> client: u32 subscription id, u64 log time (ns), payload
CLIENT_MESSAGE_DATA = 0x01  # client -> server: u32 client channel id, payload


class FoxgloveClient:
    """One connection; ``channels`` by topic, ``messages`` by subscription id."""

    def __init__(self, url: str, timeout: float = 10.0, keepalive: bool = True) -> None:
        """``keepalive=False``: no pings, so a client that stops reading stays connected."""
        self._stack = ExitStack()
        self.ws = self._stack.enter_context(connect(
            url, subprotocols=[SUBPROTOCOL], open_timeout=timeout,
            ping_interval=20.0 if keepalive else None))
        self.server_info: dict | None = None
        self.channels: dict[str, dict] = {}
        self.statuses: list[dict] = []
        self.messages: dict[int, list[tuple[int, bytes]]] = {}
        self._topic_of: dict[int, str] = {}
        self.closed = False

    def poll(self, timeout: float = 0.0) -> None:
        """Handle every frame that has arrived (waiting up to ``timeout`` s for the first)."""
        while not self.closed:
            try:
                frame = self.ws.recv(timeout=timeout)
            except TimeoutError:
                return
            except ConnectionClosed:
                self.closed = True
                return
            timeout = 0.0
            if isinstance(frame, str):
                self._text(json.loads(frame))
            elif frame[0] == MESSAGE_DATA:
                sub_id, log_time = struct.unpack_from("<IQ", frame, 1)
                self.messages.setdefault(sub_id, []).append((log_time, frame[13:]))

    def _text(self, msg: dict) -> None:
        op = msg["op"]
        if op == "serverInfo":
            self.server_info = msg
        elif op == "advertise":
            for channel in msg["channels"]:
                self.channels[channel["topic"]] = channel
        elif op == "unadvertise":
            gone = set(msg["channelIds"])
            self.channels = {t: c for t, c in self.channels.items() if c["id"] not in gone}
        elif op == "status":
            self.statuses.append(msg)

    def subscribe(self, topic: str, sub_id: int) -> None:
        """Subscribe to an advertised topic under ``sub_id``."""
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": sub_id, "channelId": self.channels[topic]["id"]}]}))
        self.messages.setdefault(sub_id, [])

    def advertise(self, channel_id: int, topic: str, schema_name: str,
                  encoding: str = "cdr") -> None:
        """Advertise a client channel (for client publish)."""
        self.ws.send(json.dumps({"op": "advertise", "channels": [
            {"id": channel_id, "topic": topic, "encoding": encoding,
             "schemaName": schema_name}]}))

    def publish(self, channel_id: int, payload: bytes) -> None:
        """Send one message on an advertised client channel."""
        self.ws.send(struct.pack("<BI", CLIENT_MESSAGE_DATA, channel_id) + payload)

    def send_raw(self, frame: bytes | str) -> None:
        """Send any frame, well-formed or not."""
        self.ws.send(frame)

    def close(self) -> None:
        """Close the connection (idempotent)."""
        self.closed = True
        self._stack.close()
