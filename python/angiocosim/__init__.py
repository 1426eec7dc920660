"""angiocosim from Python: read the traces a run records (`angiocosim.trace`).

The protocol's message classes (`angiocosim.v1.messages_pb2`) are generated from the .proto files
by the build, into build/python next to a copy of this package:

    PYTHONPATH=build/python python3 -c "import angiocosim.trace"

Needs Debian's python3-protobuf (installed by tools/setup.sh)."""
