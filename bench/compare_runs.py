#!/usr/bin/env python3
"""Where do two SLAMs' runs of one mask part? Reads runs written with --trajectories
(bench/run_frames.h) and the sequence's ground truth, aligns each run to the ground truth as the
farm does (SE(3) over its tracked frames) and prints, every STEP frames, each run's position error
in millimetres ('-' not tracked), with the mask's bit.

  compare_runs.py SEQUENCE_DIR MASK_BITS RUN.txt [RUN.txt ...] [--step 4] [--align-until F]

--align-until F: align on the tracked frames before F only, so the error after F shows where a
run starts to drift rather than being spread over the whole run by the alignment.
"""
import argparse
import numpy as np


def read_groundtruth(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith('#')]
    return np.array([[float(v) for v in r[1:4]] for r in rows])


def read_run(path):
    rows = np.loadtxt(path)
    return rows[:, 1] > 0, rows[:, 2:5]


def aligned_errors(tracked, positions, truth, align_until):
    """Per-frame error after the least-squares rigid alignment (Umeyama without scale)."""
    used = tracked & (np.arange(len(tracked)) < align_until)
    p, q = positions[used], truth[used]
    mp, mq = p.mean(0), q.mean(0)
    u, _, vt = np.linalg.svd((q - mq).T @ (p - mp))
    d = np.diag([1, 1, np.sign(np.linalg.det(u @ vt))])
    r = u @ d @ vt
    errors = np.full(len(tracked), np.nan)
    errors[tracked] = np.linalg.norm((positions[tracked] - mp) @ r.T + mq - truth[tracked], axis=1)
    return errors


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('sequence')
    parser.add_argument('mask')
    parser.add_argument('runs', nargs='+')
    parser.add_argument('--step', type=int, default=4)
    parser.add_argument('--align-until', type=int, default=10 ** 9)
    a = parser.parse_args()
    truth = read_groundtruth(a.sequence + '/groundtruth.txt')
    errors = []
    for path in a.runs:
        tracked, positions = read_run(path)
        e = aligned_errors(tracked, positions, truth, a.align_until)
        errors.append(e)
        print(f'{path}: tracked {tracked.sum()}/{len(tracked)}, ATE {np.sqrt(np.nanmean(e ** 2)) * 1000:.1f} mm')
    print('frame bit ' + ' '.join(f'{i:>6}' for i in range(len(a.runs))))
    for f in range(0, len(truth), a.step):
        cells = ' '.join('     -' if np.isnan(e[f]) else f'{e[f] * 1000:6.1f}' for e in errors)
        print(f'{f:5d}   {a.mask[f]} {cells}')


if __name__ == '__main__':
    main()
