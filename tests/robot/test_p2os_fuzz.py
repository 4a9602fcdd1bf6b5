"""The decoder on random byte streams: it never crashes, and finds every packet hidden in noise."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as hs

from gpvac.robot.pioneer.p2os import (
    NEED_DATA, ClientCommand, ClientConnection, ConfigPacket, Corrupt, FrameDecoder, OtherPacket, ServerConnection,
    SessionClosed, SessionOpened, Sip, Sync2Reply, SyncEcho, encode_sip, frame,
)


def chunks(data: bytes, rng: np.random.Generator):
    pos = 0
    while pos < len(data):
        n = int(rng.integers(1, 40))
        yield data[pos:pos + n]
        pos += n


def random_sip(rng) -> bytes:
    n = int(rng.integers(0, 8))
    sonar = tuple((int(rng.integers(0, 16)), int(rng.integers(0, 65536))) for _ in range(n))
    return encode_sip(Sip(status=int(rng.choice([0x32, 0x33])), xpos=int(rng.integers(0, 0x8000)),
                          ypos=int(rng.integers(0, 0x8000)), thpos=int(rng.integers(-2048, 2048)),
                          lvel=int(rng.integers(-500, 500)), rvel=int(rng.integers(-500, 500)),
                          battery=int(rng.integers(0, 256)), sonar=sonar, digin=int(rng.integers(0, 256))))


def noise(rng, n: int) -> bytes:
    """Random bytes with many false headers (FA FB + random count) mixed in."""
    out = bytearray(rng.integers(0, 256, n, dtype=np.uint8).tobytes())
    for _ in range(n // 10):
        at = int(rng.integers(0, max(1, n - 3)))
        out[at:at + 3] = bytes([0xFA, 0xFB, int(rng.integers(0, 256))])
    return bytes(out[:n])


def test_every_packet_hidden_in_noise_is_found():
    rng = np.random.default_rng(2024)
    for trial in range(60):
        sent, stream = [], bytearray()
        for _ in range(int(rng.integers(1, 12))):
            stream += noise(rng, int(rng.integers(0, 300)))
            packet = random_sip(rng) if rng.random() < 0.7 else frame(rng.integers(0, 256, int(rng.integers(1, 60)), dtype=np.uint8).tobytes())
            sent.append(packet)
            stream += packet
        stream += noise(rng, int(rng.integers(0, 50)))
        dec = FrameDecoder()
        found = []
        for piece in chunks(bytes(stream), rng):
            dec.feed(piece)
            while (item := dec.next()) is not None:
                if hasattr(item, "body"):
                    found.append(item.raw)
        while True:  # end of stream: give up on partial false packets and rescan what follows
            while (item := dec.next()) is not None:
                if hasattr(item, "body"):
                    found.append(item.raw)
            if dec.flush() is None and dec.next() is None:
                break
        it = iter(found)
        assert all(any(p == f for f in it) for p in sent), f"trial {trial}: a hidden packet was missed"


@settings(max_examples=300, deadline=None)
@given(hs.binary(max_size=600), hs.lists(hs.integers(1, 64), max_size=40))
def test_the_frame_decoder_accounts_for_every_byte(data, cuts):
    """bytes in = bytes in packets + bytes skipped + bytes still buffered, at every step."""
    dec = FrameDecoder()
    fed = in_frames = frames = bad = 0
    pos = 0
    for n in cuts + [len(data)]:
        piece = data[pos:pos + n]
        pos += n
        dec.feed(piece)
        fed += len(piece)
        while (item := dec.next()) is not None:
            if hasattr(item, "body"):
                assert item.raw[:2] == b"\xfa\xfb" and len(item.raw) == item.raw[2] + 3
                in_frames += len(item.raw)
                frames += 1
            else:
                bad += 1
        assert fed == in_frames + dec.skipped_bytes + dec.buffered
    while True:  # the line goes quiet: give up on partial packets and rescan what follows
        while (item := dec.next()) is not None:
            if hasattr(item, "body"):
                in_frames += len(item.raw)
                frames += 1
            else:
                bad += 1
        if dec.flush() is None:
            break
        bad += 1
    assert fed == len(data) == in_frames + dec.skipped_bytes + dec.buffered
    assert dec.buffered <= 2  # at most an incomplete header is left once the line is quiet
    assert (dec.frames, dec.bad_frames) == (frames, bad)


@settings(max_examples=300, deadline=None)
@given(hs.binary(max_size=600), hs.lists(hs.integers(1, 64), max_size=40))
def test_the_client_counts_every_corrupt_packet_it_reports(data, cuts):
    conn = ClientConnection()
    events = []
    pos = 0
    for n in cuts + [len(data)]:
        conn.receive_data(data[pos:pos + n])
        pos += n
        events += list(conn.events())
    while (bad := conn.flush()) is not None:
        events += [bad, *conn.events()]
    corrupt = [e for e in events if isinstance(e, Corrupt)]
    assert conn.corrupt_count == len(corrupt)
    assert all(isinstance(e, (Sip, Corrupt, SyncEcho, Sync2Reply, ConfigPacket, OtherPacket)) for e in events)
    assert conn.skipped_bytes <= len(data)


@settings(max_examples=300, deadline=None)
@given(hs.binary(max_size=600))
def test_random_bytes_give_the_robot_side_only_commands_and_session_events(data):
    conn = ServerConnection("Pioneer", "Pioneer", "psos1m")
    conn.receive_data(data)
    events = []
    while (event := conn.next_event()) is not NEED_DATA:
        events.append(event)
    assert all(isinstance(e, (ClientCommand, Corrupt, SessionOpened, SessionClosed)) for e in events)
    assert conn.corrupt_count == sum(isinstance(e, Corrupt) for e in events)
    # whatever the robot answers (sync echoes, the SYNC2 reply) is well-formed packets only
    out = FrameDecoder()
    out.feed(conn.data_to_send())
    while out.next() is not None:
        pass
    assert out.bad_frames == out.skipped_bytes == out.buffered == 0


@settings(max_examples=200, deadline=None)
@given(hs.binary(min_size=1, max_size=120).filter(lambda b: b"\xfa" not in b), hs.integers(0, 5))
def test_a_packet_after_any_noise_without_headers_is_found(junk, k):
    packet = encode_sip(Sip(xpos=k, sonar=((k, 100 * k),)))
    conn = ClientConnection()
    conn.receive_data(junk + packet)
    events = list(conn.events())
    assert [e for e in events if isinstance(e, Sip)] == [Sip(xpos=k, sonar=((k, 100 * k),))]
    assert not any(isinstance(e, Corrupt) for e in events)


def test_impossible_count_is_counted_not_raised():
    conn = ClientConnection()
    conn.receive_data(b"\xfa\xfb\x02\x00\x00" + b"\xfa\xfb\xff")
    events = list(conn.events())
    assert len(events) == 2 and all(isinstance(e, Corrupt) for e in events)
    assert "impossible byte count" in events[0].reason
    assert conn.corrupt_count == 2


def test_header_split_across_chunks_is_found():
    packet = encode_sip(Sip(xpos=7))
    conn = ClientConnection()
    for b in packet:
        conn.receive_data(bytes([b]))
    assert list(conn.events()) == [Sip(xpos=7)]


def test_flush_gives_up_on_a_truncated_packet_and_finds_the_next():
    packet = encode_sip(Sip(xpos=9))
    conn = ClientConnection()
    conn.receive_data(b"\xfa\xfb\x40\x01\x02" + packet)  # a false header claims 64 bytes
    assert list(conn.events()) == []
    bad = conn.flush()
    assert isinstance(bad, Corrupt) and "truncated" in bad.reason
    assert list(conn.events()) == [Sip(xpos=9)]
