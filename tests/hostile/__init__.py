"""Hostile inputs: files and arguments that used to lose data, exhaust the machine or end in a
traceback. Each case asserts its exit code, one line on stderr without a traceback, that no
file changed or was left half-written, and a bound on the memory it took (`harness`)."""
