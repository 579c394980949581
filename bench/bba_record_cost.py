#!/usr/bin/env python3
# Container version 3 (conformance/SPEC.md §2.2): container bytes per unit record of .bba files,
# read by walking the records independently of the C++ demuxer. Usage: bba_record_cost.py FILE.bba...
import sys
def varint(b, i):
    v = 0; s = 0
    while True:
        c = b[i]; i += 1; v |= (c & 0x7f) << s; s += 7
        if not c & 0x80: return v, i
def walk(path):
    b = open(path, 'rb').read()
    assert b[8] == 3, "version %d" % b[8]
    i = 12; units = 0; over = 0; payload = 0; pred = 0; pover = 0
    while i < len(b):
        start = i
        assert b[i] & 0xF0 == 0xB0
        form = b[i + 1]; i += 2
        if form < 0x80: length = form
        else:
            if form == 0xC0 or (0x80 <= form < 0xC0 and form & 63 == 63): _, i = varint(b, i)
            length, i = varint(b, i)
        covered = i + length - start
        size = covered + (1 if covered <= 30 else 2)
        if form <= 0xC0:
            units += 1; over += size - length; payload += length
            if form < 0xC0: pred += 1; pover += size - length
        i = start + size
        if form == 0xE3: break
    return units, over, payload, pred, pover, len(b)
for p in sys.argv[1:]:
    u, o, pl, pr, po, total = walk(p)
    print("%s: %d units (%d predicted), %.2f bits/unit (predicted %.2f), %.2f %% of the unit bytes, file %d bytes" % (p, u, pr, 8.0 * o / u, 8.0 * po / pr, 100.0 * o / (o + pl), total))
