#!/usr/bin/env python3
"""How often do the two SLAMs make keyframes, and what does nRefMatches count after one? Reads
traces in the adapter's columns (adapters/orbslam2/orbslam2_server.cc, ORBSLAM2_SERVER_TRACE; one
file, runs after `run` lines) or orbvo's (proxy_fidelity --trajectories DIR: DIR/*/*.trace, one
run a file) and prints, per SLAM:
  - keyframes made on tracked frames (a map's first excluded), in all and per run;
  - for a map's fourth keyframe and later (nRefMatches then counts points with 3 observations, an
    RGB-D keyframe giving 2), 1, 2, 3, 5 and 8 frames later while no other keyframe was made: the
    frame's inliers over nRefMatches (NeedNewKeyFrame makes one under 0.75), and nRefMatches over
    the keyframe's own inliers; nRefMatches split into the points the keyframe tracked or was given
    by local mapping (older), those it made itself that a second keyframe observes, and those of
    them beyond ThDepth (ORB-SLAM2's triangulated far points; orbvo counts its own points only
    while it counts every point);
  - with the local map columns (2026-12-25), a tracked frame's means: inliers, of them those the
    first stage found and those the local search added, outliers, and the local map searched
    (keyframes, points, points looked for).
Medians over keyframes. Only the standard library, as the figures must come from a bare checkout.

  trace_keyframes.py ADAPTER_TRACE [--orbvo DIR ...] [--sequences REGEX]
"""
import argparse
import collections
import glob
import os
import re
import statistics


def adapter_runs(path, sequences):
    runs, rows = [], None
    for line in open(path):
        if line.startswith('run '):
            found = re.search(r'/([^/]+)/runs/', line)
            name = found.group(1) if found else '?'
            rows = [] if re.search(sequences, name) else None
            if rows is not None:
                runs.append(rows)
        elif rows is not None:
            rows.append([int(v) for v in line.split()])
    return runs


def orbvo_runs(directory, sequences):
    return [[[int(v) for v in l.split()] for l in open(p)]
            for p in sorted(glob.glob(os.path.join(directory, '*', '*.trace')))
            if re.search(sequences, os.path.basename(os.path.dirname(p)))]


def summarise(name, runs):
    per_run = [sum(1 for r in rows if r[5] > 0 and r[2] > 0 and r[7] == 2) for rows in runs]
    print('%s: %d runs, %d keyframes, per run median %s' % (name, len(runs), sum(per_run),
                                                           statistics.median(per_run) if per_run else 0))
    after = collections.defaultdict(lambda: collections.defaultdict(list))
    for rows in runs:
        for i, kf in enumerate(rows):
            if not (kf[5] > 0 and kf[2] > 0 and kf[7] == 2 and kf[6] >= 4):
                continue
            for d in range(1, 9):
                if i + d >= len(rows) or rows[i + d][7] != 2 or rows[i + d][5] > 0:
                    break
                x = rows[i + d]
                if d not in (1, 2, 3, 5, 8) or x[10] <= 0:
                    continue
                a = after[d]
                a['inliers / nRefMatches'].append(x[2] / x[10])
                a['nRefMatches / inliers at the keyframe'].append(x[10] / kf[2])
                if len(x) >= 15 and x[9] == kf[6] - 1:  # still referring to the keyframe
                    a['  older'].append((x[10] - x[13]) / kf[2])
                    a['  own, seen twice'].append(x[13] / kf[2])
                    a['  own far, seen twice'].append(x[14] / kf[2])
    tracked = [r for rows in runs for r in rows if len(r) >= 21 and r[7] == 2 and r[16] > 0]
    if tracked:
        mean = lambda c: statistics.mean(r[c] for r in tracked)
        print('  a tracked frame (%d): inliers %.0f (first stage %.0f, local search %.0f), outliers %.0f; '
              'local map %.1f keyframes, %.0f points, %.0f looked for' %
              (len(tracked), mean(2), mean(18), mean(19), mean(20), mean(15), mean(16), mean(17)))
    for d in sorted(after):
        print('  +%d frames (%d keyframes): ' % (d, len(after[d]['inliers / nRefMatches'])) +
              ', '.join('%s %.2f' % (k.strip(), statistics.median(v)) for k, v in after[d].items()))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('adapter_trace')
    parser.add_argument('--orbvo', action='append', default=[])
    parser.add_argument('--sequences', default='.')
    args = parser.parse_args()
    summarise('ORB-SLAM2', adapter_runs(args.adapter_trace, args.sequences))
    for directory in args.orbvo:
        summarise('orbvo ' + directory, orbvo_runs(directory, args.sequences))


if __name__ == '__main__':
    main()
