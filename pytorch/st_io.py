"""Safetensors files as the studio reads and writes them, in pure Python.

Debian 12 packages no `safetensors` module, and the format is small: an
8-byte little-endian header length N, N bytes of JSON
  {"__metadata__": {"key": "value", ...},
   "name": {"dtype": "F32", "shape": [...], "data_offsets": [begin, end]}, ...}
padded with spaces, then the raw little-endian tensor bytes (offsets counted
from the end of the header). The studio's files add a checksum to the
metadata, `saae.checksum` = "fnv1a64:" + 16 hex digits of FNV-1a 64 over a
canonical text of the header (each tensor's name, dtype, shape and offsets
in name order, each other metadata entry in key order) followed by the data
(core/base/safetensors.h); a model file without it, or with a wrong one, is
refused by `saae`, so `write` always adds it.
"""

import json
import os
import struct

import numpy as np

CHECKSUM_KEY = "saae.checksum"
DTYPES = {"F32": np.dtype("<f4"), "I32": np.dtype("<i4"), "I64": np.dtype("<i8")}
_FNV_PRIME = 0x100000001B3
_MASK = (1 << 64) - 1


def fnv1a64(data, h=0xCBF29CE484222325):
    """FNV-1a 64 of bytes, continuing from h. About 10 MB/s in CPython:
    fine for model files (a few MB), too slow for a large windows file,
    whose checksum is therefore not verified here."""
    for b in data:
        h = ((h ^ b) * _FNV_PRIME) & _MASK
    return h


def canonical_text(entries, metadata):
    """entries: [(name, dtype, shape, begin, end)]; as core/base/safetensors.cpp."""
    out = bytearray()
    for name, dtype, shape, begin, end in sorted(entries, key=lambda e: e[0].encode()):
        out += name.encode() + b"\0" + dtype.encode()
        for d in shape:
            out += b"," + str(int(d)).encode()
        out += b";" + str(begin).encode() + b"," + str(end).encode() + b"\n"
    for k in sorted(metadata, key=lambda k: k.encode()):
        if k == CHECKSUM_KEY:
            continue
        out += k.encode() + b"\0" + metadata[k].encode() + b"\n"
    return bytes(out + b"--\n")


def read_header(path):
    """(metadata, {name: (dtype, shape, begin, end)}, data offset in the file)."""
    with open(path, "rb") as f:
        raw = f.read(8)
        if len(raw) < 8:
            raise ValueError(f"{path}: not a safetensors file: shorter than 8 bytes")
        (n,) = struct.unpack("<Q", raw)
        size = os.fstat(f.fileno()).st_size
        if n > size - 8 or n > 100 << 20:
            raise ValueError(f"{path}: not a safetensors file: header length {n} exceeds the file")
        try:
            header = json.loads(f.read(n))
        except ValueError as e:
            raise ValueError(f"{path}: not a safetensors file: header is not JSON ({e})")
    meta = header.pop("__metadata__", {})
    tensors = {}
    for name, d in header.items():
        dtype = d["dtype"]
        if dtype not in DTYPES:
            raise ValueError(f"{path}: tensor {name} has dtype {dtype}; F32, I32 and I64 are read")
        begin, end = d["data_offsets"]
        shape = tuple(int(s) for s in d["shape"])
        if end - begin != int(np.prod(shape, dtype=np.int64)) * DTYPES[dtype].itemsize or end + 8 + n > size:
            raise ValueError(f"{path}: tensor {name}: data_offsets do not fit its shape or the file")
        tensors[name] = (dtype, shape, begin, end)
    return meta, tensors, 8 + n


def read(path, mmap=False, verify=True):
    """(metadata, {name: numpy array}). With mmap, arrays are read-only views
    of the file (for windows files larger than memory). verify checks the
    checksum where the file has one (reads the whole file)."""
    meta, entries, base = read_header(path)
    if verify and CHECKSUM_KEY in meta:
        with open(path, "rb") as f:
            head = f.read(base)
            body = f.read()
        canon = canonical_text([(k, *v) for k, v in entries.items()], meta)
        want = "fnv1a64:%016x" % fnv1a64(body, fnv1a64(canon))
        if meta[CHECKSUM_KEY] != want:
            raise ValueError(f"{path}: checksum mismatch: the file is damaged")
    arrays = {}
    for name, (dtype, shape, begin, end) in entries.items():
        dt = DTYPES[dtype]
        if end == begin:
            arrays[name] = np.zeros(shape, dt)
        elif mmap:
            arrays[name] = np.memmap(path, dtype=dt, mode="r", offset=base + begin, shape=shape)
        else:
            with open(path, "rb") as f:
                f.seek(base + begin)
                arrays[name] = np.frombuffer(f.read(end - begin), dtype=dt).reshape(shape).copy()
    return meta, arrays


def to_bytes(tensors, metadata):
    """F32 tensors {name: array} in name order, the metadata and its checksum,
    as core/base/safetensors.cpp writes them."""
    entries, chunks, pos = [], [], 0
    for name in sorted(tensors, key=lambda k: k.encode()):
        a = np.ascontiguousarray(tensors[name], dtype="<f4")
        b = a.tobytes()
        entries.append((name, "F32", list(a.shape), pos, pos + len(b)))
        chunks.append(b)
        pos += len(b)
    body = b"".join(chunks)
    meta = {k: v for k, v in metadata.items() if k != CHECKSUM_KEY}
    meta[CHECKSUM_KEY] = "fnv1a64:%016x" % fnv1a64(body, fnv1a64(canonical_text(entries, meta)))
    header = {"__metadata__": meta}
    for name, dtype, shape, begin, end in entries:
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [begin, end]}
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * ((8 - (8 + len(text)) % 8) % 8)
    return struct.pack("<Q", len(text)) + text + body


def write_atomic(path, data):
    """Writes beside the target and renames over it (NAME.tmp.PID, the name
    the studio's writer uses, so its clean-up knows it), so a reader never
    sees half a file."""
    tmp = f"{path}.tmp.{os.getpid()}"
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    fd = os.open(os.path.dirname(os.path.abspath(path)), os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write(path, tensors, metadata):
    write_atomic(path, to_bytes(tensors, metadata))
