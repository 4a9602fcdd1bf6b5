"""The handshake transition tables and the two sans-I/O connection ends talking to each other."""

import pytest

from gpvac.errors import LocalProtocolError
from gpvac.robot.pioneer.p2os import (
    CLIENT_TRANSITIONS, NEED_DATA, SERVER_TRANSITIONS, ClientCommand, ClientConnection, Cmd, P2osCommand,
    ServerConnection, SessionClosed, SessionOpened, Sip, Sync2Reply, SyncEcho, encode_sip, reachable,
    to_dot,
)
from gpvac.robot.pioneer.p2os import _state as st


def test_tables_reach_every_state_and_only_known_states():
    assert reachable(CLIENT_TRANSITIONS, st.CLIENT_START) == set(CLIENT_TRANSITIONS)
    assert reachable(SERVER_TRANSITIONS, st.SERVER_START) == set(SERVER_TRANSITIONS)
    for table in (CLIENT_TRANSITIONS, SERVER_TRANSITIONS):
        for edges in table.values():
            assert set(edges.values()) <= set(table)
    assert "WAIT_SYNC0 -> SYNCED0" in to_dot(CLIENT_TRANSITIONS)


def pump(client: ClientConnection, server: ServerConnection, data: bytes):
    """Client bytes -> server; returns (server events, client events of the server's replies)."""
    server.receive_data(data)
    s_events = []
    while (e := server.next_event()) is not NEED_DATA:
        s_events.append(e)
    client.receive_data(server.data_to_send())
    return s_events, list(client.events())


def test_full_handshake_between_the_two_ends():
    client = ClientConnection()
    server = ServerConnection("Pioneer", "Pioneer", "psos1m")
    _, got = pump(client, server, client.send(P2osCommand(Cmd.SYNC0)))
    assert got == [SyncEcho(0)] and client.state == st.SYNCED0
    _, got = pump(client, server, client.send(P2osCommand(Cmd.SYNC1)))
    assert got == [SyncEcho(1)] and client.state == st.SYNCED1
    _, got = pump(client, server, client.send(P2osCommand(Cmd.SYNC2)))
    assert got == [Sync2Reply("Pioneer", "Pioneer", "psos1m")] and client.state == st.SYNCED
    events, _ = pump(client, server, client.send(P2osCommand(Cmd.SYNC1)))  # OPEN
    assert client.state == st.OPEN and server.serving
    assert events == [ClientCommand(1, None, None), SessionOpened()]
    client.receive_data(server.send_sip(Sip(xpos=5)))
    assert list(client.events()) == [Sip(xpos=5)]
    events, _ = pump(client, server, client.send(P2osCommand(Cmd.VEL, -100)))
    assert events == [ClientCommand(Cmd.VEL, -100, 0x1B)]
    events, _ = pump(client, server, client.send(P2osCommand(Cmd.SYNC2)))  # CLOSE
    assert client.state == st.CLOSED and server.state == st.IDLE
    assert SessionClosed("CLOSE") in events


def test_motion_commands_are_illegal_before_open():
    client = ClientConnection()
    with pytest.raises(LocalProtocolError, match="cannot send VEL in connection state UNSYNCED"):
        client.send(P2osCommand(Cmd.VEL, 100))
    assert client.state == st.UNSYNCED


def test_sip_while_syncing_means_stale_session_then_close_restarts():
    client = ClientConnection()
    client.send(P2osCommand(Cmd.SYNC0))
    client.receive_data(encode_sip(Sip()))
    assert list(client.events()) == [Sip()] and client.state == st.STALE
    with pytest.raises(LocalProtocolError):
        client.send(P2osCommand(Cmd.SYNC1))
    client.send(P2osCommand(Cmd.SYNC2))  # CLOSE
    assert client.state == st.UNSYNCED


def test_server_treats_sync0_as_pulse_while_serving():
    server = ServerConnection("Pioneer", "Pioneer", "p3dx")
    client = ClientConnection()
    for step in (0, 1, 2, 1):
        pump(client, server, client.send(P2osCommand(Cmd(step))))
    assert server.serving
    fresh = ClientConnection()
    _, got = pump(fresh, server, fresh.send(P2osCommand(Cmd.SYNC0)))
    assert got == [] and server.serving  # no echo: it was a PULSE to the serving robot


def test_server_disconnect_ends_session():
    server = ServerConnection("Pioneer", "Pioneer", "p3dx")
    client = ClientConnection()
    for step in (0, 1, 2, 1):
        pump(client, server, client.send(P2osCommand(Cmd(step))))
    server.disconnect()
    assert server.state == st.IDLE
    assert server.next_event() == SessionClosed("client disconnected")
    with pytest.raises(LocalProtocolError, match="session is open"):
        server.send_sip(Sip())


def test_timeout_while_waiting_goes_back_to_unsynced():
    client = ClientConnection()
    client.send(P2osCommand(Cmd.SYNC0))
    client.timeout()
    assert client.state == st.UNSYNCED
