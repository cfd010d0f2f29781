"""diagnostic_msgs: a status from a dict of values, an array stamped in simulation time."""
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from .stamps import time_msg

__all__ = ["OK", "WARN", "ERROR", "STALE", "status_msg", "diagnostic_array", "status_values"]

OK, WARN, ERROR, STALE = (DiagnosticStatus.OK, DiagnosticStatus.WARN,
                          DiagnosticStatus.ERROR, DiagnosticStatus.STALE)


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def status_msg(name: str, hardware_id: str, level, message: str, values: dict) -> DiagnosticStatus:
    return DiagnosticStatus(level=level if isinstance(level, bytes) else bytes([int(level)]),
                            name=name, hardware_id=hardware_id, message=message,
                            values=[KeyValue(key=str(k), value=_fmt(v)) for k, v in values.items()])


def diagnostic_array(t: float, statuses) -> DiagnosticArray:
    msg = DiagnosticArray()
    msg.header.stamp = time_msg(t)
    msg.status = list(statuses)
    return msg


def status_values(status: DiagnosticStatus) -> dict:
    return {kv.key: kv.value for kv in status.values}
