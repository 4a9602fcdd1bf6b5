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
    "ARG_INT": "_commands", "ARG_NINT": "_commands", "ARG_STR": "_commands", "CLOSE": "_commands",
    "OPEN": "_commands", "PULSE": "_commands", "SPECS": "_commands", "ClientCommand": "_commands",
    "Cmd": "_commands", "P2osCommand": "_commands", "CommandSpec": "_commands",
    "command_name": "_commands", "decode_command": "_commands", "encode_command": "_commands",
    "vel2_arg": "_commands", "vel2_split": "_commands",
    "NEED_DATA": "_connection", "ClientConnection": "_connection",
    "ServerConnection": "_connection", "SessionClosed": "_connection",
    "SessionOpened": "_connection",
    "HEADER": "_framing", "MAX_RECEIVE_COUNT": "_framing", "MAX_SEND_COUNT": "_framing",
    "Frame": "_framing", "FrameDecoder": "_framing", "checksum": "_framing",
    "frame": "_framing",
    "CONFIG_LAYOUT": "_packets", "CONFIG_TYPE": "_packets", "SIP_MOVING": "_packets",
    "SIP_STOPPED": "_packets", "ConfigPacket": "_packets", "Corrupt": "_framing",
    "OtherPacket": "_packets", "Sip": "_packets", "Sync2Reply": "_packets", "SyncEcho": "_packets",
    "encode_config": "_packets", "encode_sip": "_packets", "encode_sync2_reply": "_packets",
    "encode_sync_echo": "_packets", "parse_config": "_packets", "parse_server_packet": "_packets",
    "parse_sip": "_packets",
    "CLIENT_TRANSITIONS": "_state", "SERVER_TRANSITIONS": "_state", "reachable": "_state",
    "to_dot": "_state",
    "UNSYNCED": "_state", "WAIT_SYNC0": "_state", "WAIT_SYNC1": "_state", "WAIT_SYNC2": "_state",
    "SYNCED0": "_state", "SYNCED1": "_state", "SYNCED": "_state", "STALE": "_state", "CLOSED": "_state",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
