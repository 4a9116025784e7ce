#!/usr/bin/env python3
"""Snapshots through h5py, as a user's script writes and corrupts them.

1. A snapshot rewritten by ordinary h5py code (string attributes as Python str, which h5py stores
   as variable-length UTF-8, and as numpy bytes, stored fixed-length NULLPAD; datasets contiguous,
   without checksums, like every snapshot written before the checksums) reads back as the state
   sinter wrote, bit for bit (snapshot_equal against the original).
2. A byte flipped in the data of /particles/radius (its offset from h5py's chunk index) makes
   `sinter sinter --from` refuse the file with exit code 2, naming the file and the dataset.
Skipped (exit 77) without h5py (Debian: python3-h5py).
  h5py_snapshot.py SINTER SNAPSHOT_EQUAL SOURCE_DIR TMP_DIR
"""
import os
import shutil
import subprocess
import sys

try:
    import h5py
    import numpy as np
except ImportError:
    # Debian's python3-h5py serves Debian's interpreter; the build may have found another one.
    system = "/usr/bin/python3"
    if os.path.exists(system) and os.path.realpath(sys.executable) != os.path.realpath(system) \
            and not os.environ.get("SINTER_H5PY_RETRY"):
        os.environ["SINTER_H5PY_RETRY"] = "1"
        os.execv(system, [system] + sys.argv)
    print("h5py not installed (python3-h5py): skipped")
    sys.exit(77)

sinter, equal, src, tmp = sys.argv[1:5]
shutil.rmtree(tmp, ignore_errors=True)
os.makedirs(os.path.join(tmp, "case"))
case = os.path.join(tmp, "case")
shutil.copy(os.path.join(src, "cases", "small", "case.toml"), case)
green = os.path.join(tmp, "green.h5")
subprocess.run([sinter, "pack", case, "--to", green, "--output", os.path.join(tmp, "out"), "--quiet",
                "--no-figures"], check=True, stdout=subprocess.DEVNULL)


def fail(why):
    print("FAIL: " + why)
    sys.exit(1)


# Fixed-length NULLPAD (numpy bytes) for these, variable-length str for the other strings.
FIXED = {"format", "stage", "names"}


def copy_attrs(src_obj, dst_obj):
    for key, value in src_obj.attrs.items():
        if isinstance(value, (bytes, np.bytes_)):
            value = value.decode()
        if isinstance(value, str):
            dst_obj.attrs[key] = np.bytes_(value) if key in FIXED else value
        elif isinstance(value, (np.integer, int)):
            dst_obj.attrs[key] = int(value)
        else:
            dst_obj.attrs[key] = float(value)


rewritten = os.path.join(tmp, "h5py_written.h5")
# libver v110: sinter reads only files with checksummed metadata (docs/snapshot-format.md).
with h5py.File(green, "r") as a, h5py.File(rewritten, "w", libver=("v110", "v110")) as b:
    copy_attrs(a, b)
    for group in ("particles", "contacts", "materials"):
        g = b.create_group(group)
        copy_attrs(a[group], g)
        for name, ds in a[group].items():
            g.create_dataset(name, data=ds[()])  # contiguous, no checksum
    t = b["materials"].attrs.get_id("names").get_type()
    if t.is_variable_str() or t.get_strpad() != h5py.h5t.STR_NULLPAD:
        fail("the test did not write a fixed-length NULLPAD attribute")
    if not b.attrs.get_id("label").get_type().is_variable_str():
        fail("the test did not write a variable-length attribute")
    if b["particles/radius"].chunks is not None:
        fail("the rewritten dataset is chunked")

r = subprocess.run([equal, green, rewritten], capture_output=True, text=True)
print(r.stdout.strip(), r.stderr.strip())
if r.returncode != 0:
    fail("the h5py-written snapshot does not read as the original")

flipped = os.path.join(tmp, "flipped.h5")
shutil.copy(green, flipped)
with h5py.File(flipped, "r") as f:
    ds = f["particles/radius"]
    if ds.id.get_create_plist().get_filter_by_id(h5py.h5z.FILTER_FLETCHER32) is None:
        fail("/particles/radius has no Fletcher32 checksum")
    offset = ds.id.get_chunk_info(0).byte_offset
with open(flipped, "r+b") as f:
    f.seek(offset + 9)
    byte = f.read(1)
    f.seek(offset + 9)
    f.write(bytes([byte[0] ^ 0x10]))
r = subprocess.run([sinter, "sinter", case, "--from", flipped, "--output", os.path.join(tmp, "out_flipped"),
                    "--quiet", "--no-figures"], capture_output=True, text=True)
print("flipped bit: exit %d: %s" % (r.returncode, r.stderr.strip()))
want = flipped + ": dataset /particles/radius fails its checksum (corrupted data)"
if r.returncode != 2 or want not in r.stderr:
    fail("expected exit 2 and '%s'" % want)
print("h5py snapshots: ordinary string attributes read, a flipped data bit refused")
