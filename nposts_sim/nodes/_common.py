"""Helpers shared by the nodes: QoS profiles, read-only parameter tables, and a
subscription that reports the publisher's gid.

rclpy (Jazzy, 7.1.6, checked in the installed binding: its MessageInfo dict has
source_timestamp, received_timestamp, publication_sequence_number and
reception_sequence_number only) drops rmw's `publisher_gid`. `GidSubscription` takes the
serialized message through rcl itself (`rcl_take_serialized_message`, via ctypes on the
handle rclpy created) so the node can tell publishers apart before decoding anything; it is
an ordinary rclpy Waitable, executed by the node's executor like any subscription, and
`drain()` takes whatever is queued at once (the rig node calls it before every sample).
"""
import ctypes
import sys
import time
import ctypes.util

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.waitable import NumberOfEntities, Waitable

__all__ = ["COMMAND_QOS", "COMMAND_READER_QOS", "LATCHED_QOS", "STATE_QOS", "CLOCK_QOS", "DIAGNOSTICS_QOS", "MARKER_QOS", "ESTOP_QOS",
           "ESTOP_LATCHED_QOS",
           "declare_parameter_table", "GidSubscription"]

# Commands and states: the rclcpp SystemDefaultsQoS that ros2_control's forward_command_controller,
# joint_trajectory_controller and joint_state_broadcaster use (reliable, keep last 10, volatile).
COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
STATE_QOS = COMMAND_QOS
# The command readers: the same (reliable, volatile) QoS, so they match the same publishers,
# but 10 000 deep: every publisher shares a reader's history (one instance per topic), and a
# 10 kHz flood would push a holder's command out of a 10-deep queue between two takes. The
# node takes the queue before every sample, so a holder's command is lost only if the node
# stalls for a second of a 10 kHz flood (the depth is not part of QoS matching; with 1000, a
# loaded machine's stalls of over 100 ms dropped flood messages from the history).
COMMAND_READER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10000,
                                reliability=ReliabilityPolicy.RELIABLE,
                                durability=DurabilityPolicy.VOLATILE)
# robot_description: latched (transient local, keep last 1), as robot_state_publisher offers it
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
# /clock: reliable keep-last 1 is offered; it matches rclcpp::ClockQoS / rclpy TimeSource
# subscribers (best effort, depth 1) and reliable ones, and never queues stale times.
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
DIAGNOSTICS_QOS = COMMAND_QOS  # diagnostic_updater / aggregator: reliable, volatile
MARKER_QOS = COMMAND_QOS        # RViz MarkerArray display default: reliable, volatile
# E-stop (std_msgs/Bool, a level: true = engaged) is read by two subscriptions on one topic.
# A volatile reader matches every reliable publisher (`ros2 topic pub`, rclpy/rclcpp defaults);
# a transient-local ("latched") reader also gets the last value of a latched publisher (a button
# node offering transient local) when the rig node starts after the button was pressed. A
# transient-local reader alone would not match volatile publishers at all, a volatile one alone
# would miss a press made before it started. The level is handled idempotently, so a latched
# publisher's samples arriving on both readers do no harm.
ESTOP_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
ESTOP_LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                               reliability=ReliabilityPolicy.RELIABLE,
                               durability=DurabilityPolicy.TRANSIENT_LOCAL)


def declare_parameter_table(node, table: dict) -> dict:
    """Declare every (name -> (default, description)) read-only; return name -> value."""
    values = {}
    for name, (default, description) in table.items():
        desc = ParameterDescriptor(description=description, read_only=True)
        values[name] = node.declare_parameter(name, default, desc).value
    return values


# --- rcl through ctypes -------------------------------------------------------------------
class _Allocator(ctypes.Structure):
    _fields_ = [("allocate", ctypes.c_void_p), ("deallocate", ctypes.c_void_p),
                ("reallocate", ctypes.c_void_p), ("zero_allocate", ctypes.c_void_p),
                ("state", ctypes.c_void_p)]


class _Uint8Array(ctypes.Structure):  # rcutils_uint8_array_t == rmw_serialized_message_t
    _fields_ = [("buffer", ctypes.POINTER(ctypes.c_uint8)), ("buffer_length", ctypes.c_size_t),
                ("buffer_capacity", ctypes.c_size_t), ("allocator", _Allocator)]


class _Gid(ctypes.Structure):  # rmw_gid_t, RMW_GID_STORAGE_SIZE = 16 (rmw/types.h, Jazzy)
    _fields_ = [("implementation_identifier", ctypes.c_char_p), ("data", ctypes.c_uint8 * 16)]


class _MessageInfo(ctypes.Structure):  # rmw_message_info_t (+ slack against layout growth)
    _fields_ = [("source_timestamp", ctypes.c_int64), ("received_timestamp", ctypes.c_int64),
                ("publication_sequence_number", ctypes.c_uint64),
                ("reception_sequence_number", ctypes.c_uint64), ("publisher_gid", _Gid),
                ("from_intra_process", ctypes.c_bool), ("_slack", ctypes.c_uint8 * 64)]


_LIBS = {}


def _loaded_library(name: str):
    """The copy of `name` rclpy already loaded (found in /proc/self/maps), else by soname."""
    if name not in _LIBS:
        path = None
        try:
            with open("/proc/self/maps") as maps:
                for line in maps:
                    p = line.rsplit(None, 1)[-1]
                    if p.endswith("/" + name) or ("/" + name + ".") in p:
                        path = p
                        break
        except OSError:
            pass
        _LIBS[name] = ctypes.CDLL(path or ctypes.util.find_library(name[3:-3]) or name)
    return _LIBS[name]


def _rcl_api():
    rcl, rcutils = _loaded_library("librcl.so"), _loaded_library("librcutils.so")
    rcutils.rcutils_get_default_allocator.restype = _Allocator
    rcutils.rcutils_uint8_array_init.argtypes = [ctypes.POINTER(_Uint8Array), ctypes.c_size_t,
                                                 ctypes.POINTER(_Allocator)]
    rcutils.rcutils_uint8_array_init.restype = ctypes.c_int
    rcutils.rcutils_uint8_array_fini.argtypes = [ctypes.POINTER(_Uint8Array)]
    rcl.rcl_take_serialized_message.argtypes = [ctypes.c_void_p, ctypes.POINTER(_Uint8Array),
                                                ctypes.POINTER(_MessageInfo), ctypes.c_void_p]
    rcl.rcl_take_serialized_message.restype = ctypes.c_int32
    return rcl, rcutils


class GidSubscription(Waitable):
    """Subscription whose callback gets every batch taken together, in arrival order, as
    [(serialized bytes, publisher_gid: bytes, published at: time.monotonic() s), ...];
    `decode(raw)` makes the message of the ones it keeps."""

    _RCL_RET_OK = 0

    def __init__(self, node, msg_type, topic: str, qos: QoSProfile, callback, callback_group=None,
                 wake: bool = True):
        super().__init__(callback_group or node.default_callback_group)
        if msg_type.__class__._TYPE_SUPPORT is None:
            msg_type.__class__.__import_type_support__()
        with node.handle:
            self._handle = _rclpy.Subscription(node.handle, msg_type, topic, qos.get_c_qos_profile())
        self.topic_name = self._handle.get_topic_name()
        self._msg_type = msg_type
        self._callback = callback
        self._rcl, self._rcutils = _rcl_api()
        self._buffer = _Uint8Array()
        self._info = _MessageInfo()
        allocator = self._rcutils.rcutils_get_default_allocator()
        if self._rcutils.rcutils_uint8_array_init(ctypes.byref(self._buffer), 4096,
                                                  ctypes.byref(allocator)) != 0:
            raise MemoryError("cannot allocate the serialized-message buffer")
        # wake=False: not in the executor's wait set, so an arrival never wakes the executor;
        # the owner drains it (rig_node: before every sample)
        self._wake = wake
        if wake:
            node.add_waitable(self)
        self._node = node

    def __enter__(self):
        self._handle.__enter__()

    def __exit__(self, t, v, tb):
        self._handle.__exit__(t, v, tb)

    def get_num_entities(self):
        return NumberOfEntities(1, 0, 0, 0, 0, 0)

    def add_to_wait_set(self, wait_set):
        wait_set.add_subscription(self._handle)

    def is_ready(self, wait_set):
        return self._handle.pointer in wait_set.get_ready_entities("subscription")

    def take_data(self):
        """Everything queued, in one pass: the handle held once, one message-info struct
        reused (a flood costs a take, a copy and a tuple per message here)."""
        taken = []
        offset = time.monotonic() - time.time()  # DDS source stamps are system-clock ns
        info, buf = self._info, self._buffer
        take, info_ref, buf_ref = self._rcl.rcl_take_serialized_message, ctypes.byref(info), ctypes.byref(buf)
        gid = info.publisher_gid.data
        with self._handle:
            ptr = self._handle.pointer
            while take(ptr, buf_ref, info_ref, None) == self._RCL_RET_OK:
                src = info.source_timestamp
                taken.append((ctypes.string_at(buf.buffer, buf.buffer_length), bytes(gid),
                              src * 1e-9 + offset if src > 0 else time.monotonic()))
        return taken

    async def execute(self, taken_data):
        if taken_data:
            self._callback(taken_data)

    def drain(self) -> None:
        """Take and hand over what is queued now (outside the executor)."""
        if self._handle is not None:
            taken = self.take_data()
            if taken:
                self._callback(taken)

    def decode(self, raw: bytes):
        return deserialize_message(raw, self._msg_type)

    def destroy(self):
        if self._handle is not None:
            if self._wake:
                self._node.remove_waitable(self)
            self._handle.destroy_when_not_in_use()  # buffer kept: an executor may still hold it
            self._handle = None


def run_node(name, make, run=None, on_interrupt=None, args=None) -> int:
    """The console-script body shared by the nodes: init, build, run, clean shutdown.

    make() builds the node; run(node) -> exit code (default: spin until shutdown);
    on_interrupt(node) -> exit code on SIGINT/SIGTERM (default 0). Bad parameters or input
    (ValueError, NpostsError) and a scene the solver cannot run (CoreError, e.g. unstable
    while settling) print one line and exit 2; an error racing the shutdown of a signal is
    not one."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from nposts_sim.core.errors import CoreError
    from nposts_sim.errors import NpostsError
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = make()
        code = run(node) if run else (rclpy.spin(node) or 0)
    except (KeyboardInterrupt, ExternalShutdownException):
        code = on_interrupt(node) if on_interrupt else 0
    except (ValueError, NpostsError, CoreError) as exc:
        # bad parameters or input, or a scene the solver cannot run (e.g. unstable while
        # settling): one line, exit 2; a node that is up reports solver faults itself
        print(f"{name}: error: {exc}", file=sys.stderr, flush=True)
        code = 2
    except Exception:
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
