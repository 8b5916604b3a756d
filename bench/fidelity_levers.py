#!/usr/bin/env python3
"""Which of orbvo's two figures parts its ranking from ORB-SLAM2's: the tracking rate or the ATE?
Reads the per-mask tables of `proxy_fidelity --masks` (each mask's median USM / tracking rate /
ATE for both SLAMs) and prints per sequence Spearman's rho between ORB-SLAM2's USM and:
  - orbvo's USM (what proxy_fidelity reports);
  - orbvo's ATE with ORB-SLAM2's tracking rate, TR_orb * exp(-lambda * ATE_orbvo) ("ORB TR");
  - orbvo's tracking rate with ORB-SLAM2's ATE, TR_orbvo * exp(-lambda * ATE_orb) ("ORB ATE");
  - orbvo's USM on the masks whose tracking rates agree within 0.02 (and how many there are).
A column near 1 says that swapping that figure in would close the gap: the other figure is where
the two SLAMs part. lambda is read back from ORB-SLAM2's rows (USM = TR exp(-lambda ATE)); the
medians are taken per figure, so the swap is an estimate. Only the standard library.

  fidelity_levers.py PROXY_FIDELITY_MASKS_OUTPUT [...]
"""
import argparse
import math
import re
import statistics

SEQUENCE = re.compile(r'\s+(\S+)\s+rho -?[\d.]+, regret')
ROW = re.compile(r'\s+(\S+)\s+([\d.]+) / ([\d.]+) / ([\d.]+)\s+([\d.]+) / ([\d.]+) / ([\d.]+)\s')


def ranks(values):
    order = sorted(range(len(values)), key=lambda i: values[i])
    result = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            result[order[k]] = (i + j) / 2  # ties share their average rank, as proxy_fidelity's
        i = j + 1
    return result


def spearman(a, b):
    if len(a) < 3:
        return float('nan')
    ra, rb = ranks(a), ranks(b)
    ma, mb = statistics.mean(ra), statistics.mean(rb)
    num = sum((x - ma) * (y - mb) for x, y in zip(ra, rb))
    den = math.sqrt(sum((x - ma) ** 2 for x in ra) * sum((y - mb) ** 2 for y in rb))
    return num / den if den else float('nan')


def read_tables(path):
    """{sequence: [(orb usm, tr, ate, orbvo usm, tr, ate), ...]}"""
    tables, current = {}, None
    for line in open(path):
        found = SEQUENCE.match(line)
        if found:
            current = tables.setdefault(found.group(1), [])
            continue
        found = ROW.match(line)
        if found and current is not None:
            current.append(tuple(float(found.group(i)) for i in range(2, 8)))
    return tables


def read_lambda(tables):
    estimates = [-math.log(usm / tr) / ate for rows in tables.values() for usm, tr, ate, *_ in rows
                 if tr > 0.5 and usm > 0 and ate > 0.01]
    return statistics.median(estimates) if estimates else 10.0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('outputs', nargs='+')
    args = parser.parse_args()
    for path in args.outputs:
        tables = read_tables(path)
        if not tables:
            raise SystemExit(f'{path}: no per-mask tables (run proxy_fidelity with --masks)')
        lam = read_lambda(tables)
        print(f'{path}: lambda {lam:.2f}')
        print(f'  {"sequence":22s} {"rho":>6s} {"ORB TR":>7s} {"ORB ATE":>8s} {"same TR":>8s}')
        columns = []
        for name, rows in tables.items():
            orb = [r[0] for r in rows]
            row = (spearman(orb, [r[3] for r in rows]),
                   spearman(orb, [r[1] * math.exp(-lam * r[5]) for r in rows]),
                   spearman(orb, [r[4] * math.exp(-lam * r[2]) for r in rows]))
            same = [r for r in rows if abs(r[1] - r[4]) <= 0.02]
            same_rho = spearman([r[0] for r in same], [r[3] for r in same])
            columns.append(row)
            print(f'  {name:22s} {row[0]:6.3f} {row[1]:7.3f} {row[2]:8.3f} {same_rho:8.3f} ({len(same)}/{len(rows)})')
        medians = [statistics.median(c[k] for c in columns) for k in range(3)]
        print(f'  {"median":22s} {medians[0]:6.3f} {medians[1]:7.3f} {medians[2]:8.3f}')


if __name__ == '__main__':
    main()
