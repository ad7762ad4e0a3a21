#!/usr/bin/env python3
"""Rewrites a format-A checkpoint as format 9 by dropping the wall angles (the angles at the
last build and each wall's angle), so that same_bits.sh's dryer checksums of a build that writes
format A can be compared with those of a build before walls turned:
  scripts/checkpoint_to_format9.py out/dryer/checkpoint.bin /tmp/dryer9.bin
  cat out/dryer/series.csv /tmp/dryer9.bin | md5sum | cut -c1-16
The layout follows World::writeCheckpoint (core/io/checkpoint.cpp)."""
import struct
import sys


def main(src, dst):
    b = open(src, 'rb').read()
    at = 0
    out = bytearray()

    def take(n):
        nonlocal at
        s = b[at:at + n]
        at += n
        return s

    def vec(elem):
        n = struct.unpack('<Q', b[at:at + 8])[0]
        return take(8 + n * elem)

    if take(8) != b'DEMCKPTA':
        sys.exit(f'{src}: not a format-A checkpoint')
    out += b'DEMCKPT9'
    out += vec(1)           # the scene's text
    out += take(8 * 3 + 1)  # time, steps, rebuilds, released
    out += vec(4)           # emitter batches done
    out += vec(32)          # exit records
    out += vec(1)           # exited flags
    out += vec(8)           # wall displacements at the last build
    vec(8)                  # wall angles at the last build: dropped
    nw = struct.unpack('<Q', b[at:at + 8])[0]
    out += take(8)
    for _ in range(nw):
        out += take(1 + 6 * 8)  # active, velocity and displacement
        take(8)                 # angle: dropped
    out += b[at:]
    open(dst, 'wb').write(out)


if __name__ == '__main__':
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
