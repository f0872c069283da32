# The MAVLink codec: unit tests, the conformance check against node-mavlink, the parser fuzzer.
