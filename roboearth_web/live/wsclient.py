"""A small websocket client on the standard library (RFC 6455: handshake, masked text frames out,
text/close/ping frames in), for scripts, benchmarks and tests that follow the live pages without a
browser: ``bench/api.py`` measures live-frame latency with it.

    with WebSocket.connect("ws://127.0.0.1:8000/ws/jobs/7/", cookie="sessionid=...") as ws:
        message = ws.receive_json(timeout=5)
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import socket
import struct
import time
from typing import Any
from urllib.parse import urlsplit


class WebSocketClosed(Exception):
    """The server closed the connection; ``code`` is its close code (1006 when none was sent)."""

    def __init__(self, code: int, reason: str = "") -> None:
        super().__init__(f"websocket closed with code {code}{': ' + reason if reason else ''}")
        self.code = code
        self.reason = reason


class WebSocket:
    MAX_MESSAGE = 64 * 1024 * 1024

    def __init__(self, sock: socket.socket, leftover: bytes = b"") -> None:
        self.sock = sock
        self.buffer = leftover

    @classmethod
    def connect(cls, url: str, *, cookie: str = "", origin: str | None = None, timeout: float = 10.0) -> WebSocket:
        parts = urlsplit(url)
        if parts.scheme != "ws":
            raise ValueError(f"only ws:// URLs: {url!r}")
        host, port = parts.hostname or "127.0.0.1", parts.port or 80
        sock = socket.create_connection((host, port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode("ascii")
        path = (parts.path or "/") + (f"?{parts.query}" if parts.query else "")
        headers = [
            f"GET {path} HTTP/1.1",
            f"Host: {host}:{port}",
            "Upgrade: websocket",
            "Connection: Upgrade",
            f"Sec-WebSocket-Key: {key}",
            "Sec-WebSocket-Version: 13",
            f"Origin: {origin or f'http://{host}:{port}'}",
        ]
        if cookie:
            headers.append(f"Cookie: {cookie}")
        sock.sendall(("\r\n".join(headers) + "\r\n\r\n").encode("ascii"))
        data = b""
        while b"\r\n\r\n" not in data:
            chunk = sock.recv(4096)
            if not chunk:
                raise ConnectionError(f"no websocket handshake answer from {url}")
            data += chunk
            if len(data) > 65536:
                raise ConnectionError("handshake answer too long")
        head, _, rest = data.partition(b"\r\n\r\n")
        status = head.split(b"\r\n", 1)[0].decode("latin-1")
        if " 101 " not in status + " ":
            sock.close()
            raise ConnectionError(f"websocket handshake refused: {status}")
        return cls(sock, rest)

    # -- frames
    def _read(self, n: int, deadline: float) -> bytes:
        while len(self.buffer) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no websocket message in time")
            self.sock.settimeout(left)
            try:
                chunk = self.sock.recv(65536)
            except TimeoutError:
                raise TimeoutError("no websocket message in time") from None
            if not chunk:
                raise WebSocketClosed(1006, "connection lost")
            self.buffer += chunk
        out, self.buffer = self.buffer[:n], self.buffer[n:]
        return out

    def _send_frame(self, opcode: int, payload: bytes) -> None:
        head = bytes([0x80 | opcode])
        n = len(payload)
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 65536:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        mask = os.urandom(4)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(head + mask + masked)

    def send_text(self, text: str) -> None:
        self._send_frame(0x1, text.encode("utf-8"))

    def send_bytes(self, data: bytes) -> None:
        self._send_frame(0x2, data)

    def receive(self, timeout: float = 10.0) -> str | bytes:
        """The next text (str) or binary (bytes) message; ``WebSocketClosed`` when the server closes."""
        deadline = time.monotonic() + timeout
        message = b""
        while True:
            b0, b1 = self._read(2, deadline)
            fin, opcode, n = b0 & 0x80, b0 & 0x0F, b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2, deadline))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8, deadline))[0]
            if n > self.MAX_MESSAGE:
                raise ConnectionError(f"websocket message of {n} bytes")
            payload = self._read(n, deadline)
            if opcode == 0x8:
                code = struct.unpack(">H", payload[:2])[0] if len(payload) >= 2 else 1005
                with contextlib.suppress(OSError):
                    self._send_frame(0x8, payload[:2])
                raise WebSocketClosed(code, payload[2:].decode("utf-8", "replace"))
            if opcode == 0x9:
                self._send_frame(0xA, payload)
                continue
            if opcode == 0xA:
                continue
            message += payload
            if fin:
                return message.decode("utf-8") if opcode in (0x1, 0x0) else message

    def receive_json(self, timeout: float = 10.0) -> Any:
        message = self.receive(timeout)
        return json.loads(message)

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self._send_frame(0x8, struct.pack(">H", 1000))
        self.sock.close()

    def __enter__(self) -> WebSocket:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
