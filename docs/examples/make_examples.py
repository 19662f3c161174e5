#!/usr/bin/env python3
"""Writes the synthetic example inputs of docs/examples/ (see its README.md).

seat.csv and floor.csv are made here from fixed seeds with Python's standard library only, so a
rerun writes the same bytes. survey.csv is a ridelab-generated ISO 8608 road (a CSV in metres,
given with --survey-from) rewritten in millimetres, rounded to the micrometre, to stay small.
None of them is a measurement.

    ridelab road generate --class C --length 500 --spacing 0.1 --tracks 2 --seed 7 -o road-m.csv
    python3 docs/examples/make_examples.py docs/examples --survey-from road-m.csv
"""
import math
import random
import sys

FS = 250.0  # Hz
SECONDS = 20.0


def noise(rng, n, cutoff_hz):
    """Gaussian noise through a two-pole low-pass (two cascaded one-pole sections)."""
    a = math.exp(-2.0 * math.pi * cutoff_hz / FS)
    y1 = y2 = 0.0
    out = []
    for _ in range(n):
        y1 = a * y1 + (1.0 - a) * rng.gauss(0.0, 1.0)
        y2 = a * y2 + (1.0 - a) * y1
        out.append(y2)
    rms = math.sqrt(sum(v * v for v in out) / n)
    return [v / rms for v in out]


def seat(n):
    """Vertical seat acceleration, m/s²: body bounce, pitch, wheel hop, road noise, one shock."""
    rng = random.Random(2631)
    w = noise(rng, n, 8.0)
    x = []
    for i in range(n):
        t = i / FS
        v = 0.35 * math.sin(2 * math.pi * 1.3 * t) + 0.20 * math.sin(2 * math.pi * 4.8 * t + 0.7)
        v += 0.08 * math.sin(2 * math.pi * 11.5 * t + 1.9) + 0.25 * w[i]
        if 12.0 <= t < 12.6:  # a pothole: a decaying 5 Hz transient
            v += 2.5 * math.exp(-(t - 12.0) / 0.12) * math.sin(2 * math.pi * 5.0 * (t - 12.0))
        x.append(v)
    return x


def floor(n):
    """Fore-and-aft floor acceleration, g: a 1.8 Hz surge and low-passed noise."""
    rng = random.Random(8041)
    w = noise(rng, n, 3.0)
    return [0.012 * math.sin(2 * math.pi * 1.8 * i / FS) + 0.010 * w[i] for i in range(n)]


def survey(source, target):
    """distance_m,left_m,right_m (metres) -> distance_m,left_mm,right_mm (mm, 3 decimals)."""
    with open(source) as f, open(target, "w", newline="\n") as g:
        header = f.readline().strip()
        if header != "distance_m,left_m,right_m":
            sys.exit(f"{source}: expected the header distance_m,left_m,right_m, got {header}")
        g.write("distance_m,left_mm,right_mm\n")
        for line in f:
            x, left, right = (float(v) for v in line.split(","))
            g.write(f"{x:.2f},{1000 * left:.3f},{1000 * right:.3f}\n")


def main(folder):
    n = int(SECONDS * FS)
    with open(f"{folder}/seat.csv", "w", newline="\n") as f:
        f.write("time_s,seat_z\n")
        for i, v in enumerate(seat(n)):
            f.write(f"{i / FS:.3f},{v:.5f}\n")
    with open(f"{folder}/floor.csv", "w", newline="\n") as f:
        f.write("floor_x\n")
        for v in floor(n):
            f.write(f"{v:.6f}\n")


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--survey-from" in args:
        i = args.index("--survey-from")
        survey(args[i + 1], f"{args[0] if i > 0 else '.'}/survey.csv")
        del args[i : i + 2]
    main(args[0] if args else ".")
