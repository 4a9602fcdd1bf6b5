"""The one exception tree of gpvac.

::

    GpvacError
    ├── ConfigError            a config file or --set override is wrong (names file, section, key)
    ├── RoomError              a room file/image cannot be used (names file, line/column or pixel)
    ├── ProgramError           program text cannot be parsed (names the position)
    ├── SimError               the simulator was asked something impossible
    ├── CheckpointError        a checkpoint is missing, corrupt or incompatible
    ├── OutputError            a file or folder cannot or must not be written (names the path)
    ├── ProtocolError
    │   └── LocalProtocolError     we were about to send something illegal
    ├── RobotConnectionError   (also OSError) the port would not open or went silent
    └── RobotTimeoutError      (also TimeoutError) no reply in time

Plain ``ValueError`` stays for bad argument values passed by Python callers. What the robot
gets wrong (a bad checksum, an impossible byte count, a truncated packet) is never raised: the
codec counts it and returns a ``Corrupt`` event, as the Pioneer manuals tell a client to do;
a robot that stops answering is a RobotConnectionError.
"""

from __future__ import annotations


class GpvacError(Exception):
    """Base class of every error gpvac raises on purpose."""


class ConfigError(GpvacError):
    """A configuration file or override is invalid."""


class RoomError(GpvacError):
    """A room description cannot be loaded or used."""


class ProgramError(GpvacError):
    """Program text is malformed or uses unknown primitives."""

    def __init__(self, message: str, position: int | None = None, text: str | None = None):
        self.position = position
        self.text = text
        if position is not None and text is not None:
            line = text.count("\n", 0, position) + 1
            col = position - (text.rfind("\n", 0, position) + 1) + 1
            message = f"{message} (line {line}, column {col})"
        super().__init__(message)


class SimError(GpvacError):
    """The simulator was given inputs it cannot work with."""


class CheckpointError(GpvacError):
    """A checkpoint is missing, corrupt or belongs to another run."""


class OutputError(GpvacError):
    """An output path cannot or must not be written: a special place, a link, an input."""


class ProtocolError(GpvacError):
    """Base of robot-protocol errors."""


class LocalProtocolError(ProtocolError):
    """We built an illegal command (e.g. an argument out of range)."""


class RobotConnectionError(GpvacError, OSError):
    """The connection to the robot could not be opened or was lost."""


class RobotTimeoutError(GpvacError, TimeoutError):
    """The robot did not answer in time."""
