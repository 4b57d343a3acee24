#!/usr/bin/env python3
"""Independent reader of .flut files (docs/format.md), for checking the spec: python3 read_flut.py FILE.flut"""
import struct, sys, numpy as np
b = open(sys.argv[1], 'rb').read()
def fnv(bs):
    h = 0xcbf29ce484222325
    for x in bs: h = ((h ^ x) * 0x100000001b3) & 0xffffffffffffffff
    return h
assert b[:8] == b'FIBERLUT'
ver, tag, hl, count = struct.unpack_from('<IIII', b, 8)
mo, ml, po, pl, mh, ph, hh = struct.unpack_from('<QQQQQQQ', b, 24)
assert tag == 0x0A0B0C0D and hl == 80 and hh == fnv(b[:72]) and mh == fnv(b[mo:mo+ml]) and ph == fnv(b[po:])
assert po + pl == len(b)
md = b[mo:mo+ml]; pos = 0
def var():
    global pos
    r = s = 0
    while True:
        x = md[pos]; pos += 1; r |= (x & 0x7f) << s; s += 7
        if x < 0x80: return r
def string():
    global pos
    n = var(); s = md[pos:pos+n].decode(); pos += n; return s
def f64():
    global pos
    v = struct.unpack_from('<d', md, pos)[0]; pos += 8; return v
def vec(f): return [f() for _ in range(var())]
def byte():
    global pos
    v = md[pos]; pos += 1; return v
prov = (string(), string())
def material():
    m = dict(name=string(), model=string(), params=vec(lambda: (string(), vec(f64))), repr=var(),
             lobes=vec(byte), axes=vec(lambda: dict(name=string(), role=var(), warp=var(), lo=f64(), hi=f64(), nodes=var())),
             mirror=byte(), array=dict(dtype=var(), offset=var(), len=var()), color=byte())
    return m
mats = vec(material)
assert pos == len(md) and count == len(mats)
print(prov)
for m in mats:
    print(m['name'], m['model'], m['params'], m['repr'], m['lobes'], m['axes'], m['mirror'], m['array'])
    a = m['array']
    arr = np.frombuffer(b, dtype='<f2' if a['dtype'] == 0 else '<f4', count=a['len'], offset=po + a['offset'])
    shape = [len(m['lobes'])] + [ax['nodes'] for ax in m['axes']] + [m['color'] + 2 if m['repr'] == 0 else m['color']]
    arr = arr.reshape(shape)
    print(shape, arr[0, 1, 0])  # R lobe, theta_i node 1 (0 rad), phi = 0
