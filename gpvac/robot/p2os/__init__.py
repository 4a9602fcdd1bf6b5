"""The Pioneer (PSOS / P2OS / AROS) serial protocol as a sans-I/O codec: bytes in, events out.

Nothing here does I/O or imports pyserial. Client side (the driver)::

    conn = ClientConnection(supported=model.commands)
    port.write(conn.send(P2osCommand(Cmd.SYNC0)))
    conn.receive_data(port.read(64))
    while (event := conn.next_event()) is not NEED_DATA:
        ...   # SyncEcho, Sync2Reply, Sip, ConfigPacket, OtherPacket, Corrupt

Robot side (the emulator): :class:`ServerConnection` decodes client commands, answers the
sync steps by itself and encodes SIPs.
"""

from gpvac.robot.p2os._commands import (
    ARG_INT, ARG_NINT, ARG_STR, CLOSE, OPEN, PULSE, SPECS, ClientCommand, Cmd, P2osCommand, CommandSpec,
    command_name, decode_command, encode_command, vel2_arg, vel2_split,
)
from gpvac.robot.p2os._connection import (
    NEED_DATA, ClientConnection, ServerConnection, SessionClosed, SessionOpened,
)
from gpvac.robot.p2os._framing import (
    HEADER, MAX_RECEIVE_COUNT, MAX_SEND_COUNT, BadFrame, Frame, FrameDecoder, checksum, frame,
)
from gpvac.robot.p2os._packets import (
    CONFIG_LAYOUT, CONFIG_TYPE, SIP_MOVING, SIP_STOPPED, ConfigPacket, Corrupt, OtherPacket, Sip,
    Sync2Reply, SyncEcho, encode_config, encode_sip, encode_sync2_reply, encode_sync_echo, parse_config,
    parse_server_packet, parse_sip,
)
from gpvac.robot.p2os._state import CLIENT_TRANSITIONS, SERVER_TRANSITIONS, reachable, to_dot

__all__ = [
    "ARG_INT", "ARG_NINT", "ARG_STR", "BadFrame", "CLIENT_TRANSITIONS", "CLOSE", "CONFIG_LAYOUT",
    "CONFIG_TYPE", "ClientCommand", "ClientConnection", "Cmd", "P2osCommand", "CommandSpec", "ConfigPacket",
    "Corrupt", "Frame", "FrameDecoder", "HEADER", "MAX_RECEIVE_COUNT", "MAX_SEND_COUNT", "NEED_DATA",
    "OPEN", "OtherPacket", "PULSE", "SERVER_TRANSITIONS", "SIP_MOVING", "SIP_STOPPED", "SPECS",
    "ServerConnection", "SessionClosed", "SessionOpened", "Sip", "Sync2Reply", "SyncEcho", "checksum",
    "command_name", "decode_command", "encode_command", "encode_config", "encode_sip",
    "encode_sync2_reply", "encode_sync_echo", "frame", "parse_config", "parse_server_packet",
    "parse_sip", "reachable", "to_dot", "vel2_arg", "vel2_split",
]
