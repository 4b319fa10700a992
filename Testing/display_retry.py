#!/usr/bin/env python3
"""Runs a test command and runs it again (at most twice more) when it failed
only because the X server refused the connection ("bad X server connection"
from VTK's X render window). On this Debian's Xvfb, under load, about 3 in
100 new connections are closed by the server at once (measured with a loop of
XOpenDisplay: 53 of 2000); a test that dies of that says nothing about the
plugin. Any other failure is passed on as it is, with its output.

Usage: display_retry.py <command> [args...]
"""
import subprocess
import sys

SIGNS = ("bad X server connection", "cannot open display", "could not connect to display")


def main():
    cmd = sys.argv[1:]
    if not cmd:
        print("usage: display_retry.py <command> [args...]", file=sys.stderr)
        return 2
    for attempt in range(3):
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace")
        sys.stdout.write(r.stdout)
        sys.stdout.flush()
        if r.returncode == 0 or not any(s in r.stdout for s in SIGNS):
            return r.returncode
        print("[display_retry] the X server refused the connection (attempt %d of 3); running again"
              % (attempt + 1), flush=True)
    return r.returncode


if __name__ == "__main__":
    sys.exit(main())
