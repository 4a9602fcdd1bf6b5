"""The Pioneer (PSOS / P2OS / AROS) serial protocol as a sans-I/O codec: bytes in, events out.

Nothing here does I/O or imports pyserial. Client side (the driver)::

    conn = ClientConnection(supported=model.commands)
    port.write(conn.send(P2osCommand(Cmd.SYNC0)))
    conn.receive_data(port.read(64))
    while (event := conn.next_event()) is not NEED_DATA:
        ...   # SyncEcho, Sync2Reply, Sip, ConfigPacket, OtherPacket, Corrupt

Robot side (the emulator): :class:`ServerConnection` decodes client commands, answers the
sync steps by itself and encodes SIPs.

Names load on first use (gpvac._lazy).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "_commands": ("ARG_INT", "ARG_NINT", "ARG_STR", "CLOSE", "OPEN", "PULSE", "SPECS", "ClientCommand", "Cmd",
        "P2osCommand", "CommandSpec", "command_name", "decode_command", "encode_command", "vel2_arg",
        "vel2_split"),
    "_connection": ("NEED_DATA", "ClientConnection", "ServerConnection", "SessionClosed", "SessionOpened"),
    "_framing": ("HEADER", "MAX_RECEIVE_COUNT", "MAX_SEND_COUNT", "Frame", "FrameDecoder", "checksum", "frame",
        "Corrupt"),
    "_packets": ("CONFIG_LAYOUT", "CONFIG_TYPE", "SIP_MOVING", "SIP_STOPPED", "ConfigPacket", "OtherPacket", "Sip",
        "Sync2Reply", "SyncEcho", "encode_config", "encode_sip", "encode_sync2_reply", "encode_sync_echo",
        "parse_config", "parse_server_packet", "parse_sip"),
    "_state": ("CLIENT_TRANSITIONS", "SERVER_TRANSITIONS", "reachable", "to_dot", "UNSYNCED", "WAIT_SYNC0",
        "WAIT_SYNC1", "WAIT_SYNC2", "SYNCED0", "SYNCED1", "SYNCED", "STALE", "CLOSED"),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
