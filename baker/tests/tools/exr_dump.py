"""Dump an EXR file written by `fiberlut bake` with the reference OpenEXR library (PyPI
package `OpenEXR`), independently of the Rust exr crate: every part's name, size, and the
raw f16 bit patterns of every channel, plus the fiberlut metadata attribute, as JSON.

Usage: python3 exr_dump.py FILE.exr
"""
import json
import sys

import numpy as np
import OpenEXR


def main(path):
    out = {"parts": []}
    with OpenEXR.File(path, separate_channels=True) as f:
        for part in f.parts:
            header = part.header
            meta = header.get("fiberlut")
            if meta is not None and "metadata" not in out:
                raw = getattr(meta, "data", meta)
                out["metadata"] = bytes(raw).decode("utf-8")
            channels = {}
            for name, ch in part.channels.items():
                px = np.asarray(ch.pixels)
                if px.dtype != np.float16:
                    raise SystemExit(f"channel {name} of part {part.name()} is {px.dtype}, not float16")
                channels[name] = px.reshape(-1).view(np.uint16).tolist()
            h, w = np.asarray(next(iter(part.channels.values())).pixels).shape[:2]
            out["parts"].append({"name": part.name(), "width": int(w), "height": int(h), "channels": channels})
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
