#!/usr/bin/env python3
"""Mask files `maskfarm slam --mask` reads, from an export's labels and from a synthetic scene's
oracle.txt, in the sequence's own class order.

  label_files.py export EXPORT_DIR SEQUENCE OUT      the farm's label of SEQUENCE
  label_files.py oracle SCENE_DIR OUT                the scene's oracle (1 where the class moves)
  label_files.py constant SCENE_DIR 0|1 OUT          never / always (frames and classes from oracle.txt)
"""
import json
import os
import sys


def write(path, columns):
    with open(path, "w") as f:
        f.write(json.dumps(["".join(str(b) for b in c) for c in columns]) + "\n")


def oracle(scene):
    with open(os.path.join(scene, "oracle.txt")) as f:
        lines = [l.split() for l in f if l.strip()]
    header = [l for l in lines if l[0] == "#" and "timestamp" in l][0]
    classes = header[header.index("timestamp") + 1:]
    rows = [l for l in lines if l[0] != "#"]
    # The sequence's class order: its mask folders by name, as maskfarm reads them.
    order = sorted(d for d in os.listdir(os.path.join(scene, "masks")) if not d.startswith("."))
    return order, [[int(r[1 + classes.index(c)]) if c in classes else 0 for r in rows] for c in order]


def main(argv):
    if argv[0] == "export":
        folder, name, out = argv[1:]
        with open(os.path.join(folder, name + ".json")) as f:
            meta = json.load(f)
        columns = [[row[meta["classes"].index(c)] for row in meta["labels"]] for c in meta["sequence_classes"]]
        write(out, columns)
    elif argv[0] == "oracle":
        write(argv[2], oracle(argv[1])[1])
    elif argv[0] == "constant":
        _, columns = oracle(argv[1])
        write(argv[3], [[int(argv[2])] * len(c) for c in columns])
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
