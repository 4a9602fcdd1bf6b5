from gpvac.sim.ascii_room import parse_ascii_room


def test_starts_are_numbered_from_the_south_west():
    room = parse_ascii_room("#####\n#v.<#\n#.>.#\n#^..#\n#####\n")
    assert [(p.row, p.col, p.heading) for p in room.starts] == [(3, 1, 0), (2, 2, 1), (1, 1, 2), (1, 3, 3)]
