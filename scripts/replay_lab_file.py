#!/usr/bin/env python3
"""Replays a lab sensor file at lab speed (or faster), as a live SmartRock receiver would send it: the header first,
then each row when its `time` has come (time 0 = the first row, or --start). For trying `pavedem run
--sensor-stream` without a sensor:

    scripts/replay_lab_file.py LAB.csv | pavedem run SCENE --sensor-stream -
    scripts/replay_lab_file.py LAB.csv --tcp 5555 &      # connects to pavedem run SCENE --sensor-stream tcp:5555
    scripts/replay_lab_file.py LAB.csv --speed 10 > PIPE # ten times lab speed into a named pipe

Comment lines (#) are passed on. Standard library only.
"""
import argparse
import socket
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file")
    ap.add_argument("--speed", type=float, default=1.0, help="times lab speed (default 1); 0: as fast as possible")
    ap.add_argument("--start", type=float, default=None, help="lab time that is sent at once (default: first row)")
    ap.add_argument("--tcp", type=int, default=None, help="send to 127.0.0.1:PORT instead of standard output")
    a = ap.parse_args()
    if a.tcp is not None:
        t0 = time.time()
        while True:
            try:
                sock = socket.create_connection(("127.0.0.1", a.tcp), timeout=5)
                break
            except OSError:
                if time.time() - t0 > 60:
                    sys.exit(f"replay: nothing listens on 127.0.0.1:{a.tcp}")
                time.sleep(0.2)
        out = sock.makefile("w")
    else:
        out = sys.stdout
    with open(a.file) as f:
        lines = f.read().splitlines()
    header = None
    col = 0
    begin = time.monotonic()
    first = a.start
    try:
        for line in lines:
            if not line.strip() or line.lstrip().startswith("#"):
                out.write(line + "\n")
                continue
            if header is None:
                header = [c.strip() for c in line.split(",")]
                col = header.index("time")
                out.write(line + "\n")
                out.flush()
                continue
            try:
                t = float(line.split(",")[col])
            except (ValueError, IndexError):
                t = None
            if t is not None and a.speed > 0:
                if first is None:
                    first = t
                wait = (t - first) / a.speed - (time.monotonic() - begin)
                if wait > 0:
                    out.flush()
                    time.sleep(wait)
            out.write(line + "\n")
        out.flush()
    except BrokenPipeError:
        sys.exit("replay: the reader closed the stream")


if __name__ == "__main__":
    main()
