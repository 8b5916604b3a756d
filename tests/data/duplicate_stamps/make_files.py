#!/usr/bin/env python3
"""Writes gt.txt and est.txt (TUM format: stamp tx ty tz qx qy qz qw) for the duplicate-stamp
test of tests/evaluation_test.cc. Run from this folder; the files are committed, this says how
they were made.

gt.txt:  201 poses, 200 Hz from t = 1 s, on a 3D curve. The pose at 1.5 s appears twice; the
         second copy is 5 m off (evo's nearest association takes the first of equal stamps).
est.txt: 21 poses, 20 Hz, each 2 ms after a ground-truth stamp: the ground-truth pose there, moved
         by a known rigid transform T. The stamp 1.502 s appears twice, written in 17 digits that
         round to the same double (as in evo's V102.txt); the two poses are T(p + d) and T(p - d),
         |d| = 5 cm. The last pose (2.302 s) has no ground truth within 10 ms.
"""
import math


def position(t):
    return (math.sin(1.3 * t) + 0.2 * t, math.cos(0.7 * t) - 0.1 * t * t, 0.5 * t + 0.1 * math.sin(3 * t))


def quaternion(t):  # x y z w, a rotation about a slowly turning axis
    a = 0.4 * t
    axis = (math.cos(t), math.sin(t), 1.0)
    n = math.sqrt(sum(c * c for c in axis))
    s = math.sin(a / 2)
    return (axis[0] / n * s, axis[1] / n * s, axis[2] / n * s, math.cos(a / 2))


# T: rotation of 30 degrees about z, then a translation.
C, S = math.cos(math.radians(30)), math.sin(math.radians(30))


def moved(p):
    return (C * p[0] - S * p[1] + 2.0, S * p[0] + C * p[1] - 1.0, p[2] + 0.5)


def line(stamp, p, q):
    return stamp + " " + " ".join("%.9f" % v for v in p) + " " + " ".join("%.9f" % v for v in q) + "\n"


with open("gt.txt", "w") as gt:
    gt.write("# ground truth: 200 Hz, the stamp 1.500000 twice (the second copy 5 m off)\n")
    for i in range(201):
        t = 1.0 + 0.005 * i
        gt.write(line("%.6f" % t, position(t), quaternion(t)))
        if i == 100:
            p = position(t)
            gt.write(line("%.6f" % t, (p[0] + 5, p[1] + 5, p[2] + 5), quaternion(t)))

d = (0.03, 0.0, 0.04)
with open("est.txt", "w") as est:
    est.write("# estimate: 20 Hz, 2 ms after the ground truth; 1.502 twice; 2.302 unmatched\n")
    for j in range(21):
        t = 1.0 + 0.05 * j
        p, q = position(t), quaternion(t)
        if j == 10:
            est.write(line("1.5020000000000001e+00", moved(tuple(a + b for a, b in zip(p, d))), q))
            est.write(line("1.502e+00", moved(tuple(a - b for a, b in zip(p, d))), q))
        else:
            est.write(line("%.17e" % (t + 0.002), moved(p), q))
    est.write(line("%.17e" % 2.302, moved(position(2.3)), quaternion(2.3)))
