"""Real SIFT descriptors of ../shared/data for bench/retrieval, by OpenCV (a peer).

Writes OUT: u32 count of photos, then per photo: u32 location-name length,
name bytes, u32 image-name length, name bytes, u32 descriptor count, count x
128 bytes. OpenCV's SIFT descriptors are already 512 x unit vector, saturated
at 255 (integer-valued floats), the same quantisation as the project's.
"""
import os
import struct
import sys

import cv2
import numpy as np

data, out, nfeatures = sys.argv[1], sys.argv[2], int(sys.argv[3])
sets = [("sceaux", os.path.join(data, "sceaux", "images")), ("fountain", os.path.join(data, "fountain", "image"))]
sift = cv2.SIFT_create(nfeatures=nfeatures)
records = []
for loc, folder in sets:
    for name in sorted(os.listdir(folder)):
        if not name.lower().endswith((".jpg", ".jpeg", ".png")):
            continue
        img = cv2.imread(os.path.join(folder, name), cv2.IMREAD_GRAYSCALE)
        _, desc = sift.detectAndCompute(img, None)
        desc = np.zeros((0, 128), np.uint8) if desc is None else np.clip(np.rint(desc), 0, 255).astype(np.uint8)
        records.append((loc, name, desc))
        print(f"  {loc}/{name}: {len(desc)} descriptors", file=sys.stderr)
tmp = out + ".partial"
with open(tmp, "wb") as f:
    f.write(struct.pack("<I", len(records)))
    for loc, name, desc in records:
        for s in (loc, name):
            b = s.encode()
            f.write(struct.pack("<I", len(b)))
            f.write(b)
        f.write(struct.pack("<I", len(desc)))
        f.write(desc.tobytes())
os.replace(tmp, out)
