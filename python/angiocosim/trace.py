"""Read an angiocosim trace (`RUN/trace.pb`) record by record, without holding the file in memory.

    from angiocosim import trace
    with trace.open("runs/lac/trace.pb") as t:
        print(t.header.run_id, t.header.seed, t.header.build_id)
        for record in t.records():                # TraceRecord, checksum checked
            e = record.envelope()                 # the Envelope (angiocosim.v1.messages_pb2)
            if e.HasField("mechanics_reply"):
                print(e.step, e.mechanics_reply.kinematics.displacement[:3])  # u of node 0
        print(t.complete, t.problem)              # known once the records are read

In a slim trace (the default) a frame's GrowthReply has a network_reference instead of its network
(the .vtp frame holds it) and a GrowthStep a kinematics_reference instead of its kinematics (the
previous step's mechanics replies, folded: docs/protocol.md, "Traces").

File layout (docs/protocol.md, "Traces"): the 8 bytes `ANGIOTR1`; the TraceHeader; then one
TraceRecord per message and a last one holding only TraceEnd. Each message is preceded by its
length as a protobuf varint and ends with a fixed64 checksum field (7 in the header, 8 in a
record): FNV-1a 64 of the message's bytes before that field. A record that is cut off or fails
its checksum ends the reading: `complete` is then False and `problem` says where, as angio-trace
says it; nothing after it is returned as if it were sound.
"""
import builtins
import struct

from angiocosim.v1 import messages_pb2 as pb

MAGIC = b"ANGIOTR1"
HEADER_CHECKSUM_FIELD, RECORD_CHECKSUM_FIELD = 7, 8


class TraceError(Exception):
    """The file is not a trace, or its header is damaged."""


def fnv1a64(data):
    h = 0xcbf29ce484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def checksum_matches(data, field):
    if len(data) < 9 or data[-9] != (field << 3 | 1):
        return False
    return struct.unpack("<Q", data[-8:])[0] == fnv1a64(data[:-9])


def read_varint(f):
    """The next varint of the file; None at a clean end of file, ValueError when cut off."""
    value, shift = 0, 0
    while True:
        b = f.read(1)
        if not b:
            if shift == 0:
                return None
            raise ValueError("the file ends inside a length")
        value |= (b[0] & 0x7F) << shift
        if not b[0] & 0x80:
            return value
        shift += 7
        if shift >= 64:
            raise ValueError("a length of more than 64 bits")


class Record:
    """One TraceRecord; envelope() parses the message it holds."""

    def __init__(self, message):
        self.message = message
        self.channel = message.channel
        self.direction = pb.Direction.Name(message.direction)  # "REQUEST" or "REPLY"
        self.wire_bytes = message.wire_bytes

    def envelope(self):
        e = pb.Envelope()
        e.ParseFromString(self.message.envelope)
        return e


class Trace:
    def __init__(self, path, check=True):
        self.path = path
        self.check = check  # False skips the checksums (pure Python: about 10 s per 100 MB)
        self._f = builtins.open(path, "rb")
        if self._f.read(len(MAGIC)) != MAGIC:
            raise TraceError(f"{path}: not an angiocosim trace (no ANGIOTR1 magic)")
        try:
            length = read_varint(self._f)
        except ValueError as e:
            raise TraceError(f"{path}: damaged header ({e})")
        data = self._f.read(length or 0)
        if length is None or len(data) != length or not checksum_matches(data, HEADER_CHECKSUM_FIELD):
            raise TraceError(f"{path}: damaged header (checksum mismatch or cut off)")
        self.header = pb.TraceHeader()
        self.header.ParseFromString(data)
        self.complete, self.ended, self.problem = None, False, ""
        self.end = None
        self.count = 0

    def records(self):
        """Yields every sound record; sets complete / problem when done."""
        while True:
            start = self._f.tell()
            try:
                length = read_varint(self._f)
            except ValueError:
                length = -1
            if length is None:
                break
            data = self._f.read(length) if length >= 0 else b""
            if length < 0 or len(data) != length:
                self._stop(f"record {self.count + 1} at byte {start} is cut off or its length is damaged")
                return
            if self.ended:
                self._stop(f"bytes after the end record, from byte {start}")
                return
            message = pb.TraceRecord()
            if self.check and not checksum_matches(data, RECORD_CHECKSUM_FIELD):
                self._stop(f"record {self.count + 1} at byte {start} is damaged (checksum mismatch)")
                return
            message.ParseFromString(data)
            if message.HasField("end"):
                self.ended, self.end = True, message.end
                continue
            self.count += 1
            yield Record(message)
        if not self.ended:
            self._stop(f"no end record after {self.count} records: the trace was cut off "
                       "(its run was killed, or is still going)")
        elif self.end.records != self.count:
            self._stop(f"the end record counts {self.end.records} records, the trace holds {self.count}")
        else:
            self.complete = True

    def _stop(self, problem):
        self.complete, self.problem = False, problem

    def close(self):
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def open(path, check=True):  # noqa: A001 (the reader's verb)
    """The trace at path; check=False reads records without verifying their checksums."""
    return Trace(path, check)
