"""CommandLease: an explicit acquire / release of the posts on a command topic of one's own
(issue 15), without ROS; RigConsole holds one, rig_node maps it onto topics and services.

A client that calls acquire() gets a topic of its own (`<post_commands_topic>/<token>`); while
the lease lasts, the node reads commands on that topic only and no longer reads the shared
command topics at all, so another publisher's traffic there (a flood) never reaches the node's
process: DDS does not deliver to a reader that does not exist. The lease lasts `lease_s`
(wall clock) after the acquire and after every command accepted on its topic, and ends with
release(), with reset, or when it runs out; then the shared topics are read again. Control
authority on the lease's topic is the ordinary one (its first publisher holds the posts).
"""
from __future__ import annotations

import math


class CommandLease:
    def __init__(self, lease_s: float):
        self.lease_s = lease_s
        self.token = ""            # "" = no lease: the shared topics are read
        self.granted = 0
        self.ended = 0
        self.last_end = "none"
        self._until = -math.inf
        self._serial = 0

    @property
    def active(self) -> bool:
        return bool(self.token)

    def acquire(self, now_s: float) -> str:
        """A new lease's token (the caller checked that nobody holds the posts)."""
        self._serial += 1
        self.token = f"lease_{self._serial}"
        self.granted += 1
        self._until = now_s + self.lease_s
        return self.token

    def renew(self, now_s: float) -> None:
        """A command was accepted on the lease's topic at now_s."""
        if self.token:
            self._until = max(self._until, now_s + self.lease_s)

    def expired(self, now_s: float) -> bool:
        return bool(self.token) and now_s > self._until

    def end(self, why: str) -> str:
        """End the lease (release, reset, expiry); the token it had."""
        token, self.token, self._until = self.token, "", -math.inf
        if token:
            self.ended += 1
            self.last_end = f"{token}: {why}"
        return token
