#!/usr/bin/env python3
"""Compares a calibration the daemon produced with the feeder's true error.

Usage: check_calibration.py CAL_RESULT.json TRUTH.json [--range-g 2] [--factor 2.5]

For 2000 directions spread over the sphere it builds the reading the simulated sensor gives at
rest (the truth inverted: p = M_t^-1 (g u) + b_t), corrects it with the daemon's calibration and
measures the error against g u: the RMS of the error vector's length, the measure (and the
Fibonacci points) of lib/calib/error_metric.hpp and of the predicted error. Passes when the RMS error is within `factor` times the
predicted RMS error the calibration reports (plus 0.5 mg for rounding), and prints both.
Standard library only: it runs in the test VM's chroot with the host's python3.
"""
import json
import math
import sys

G = 9.80665


def inverse3(m):
    a, b, c = m[0]
    d, e, f = m[1]
    g, h, i = m[2]
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if abs(det) < 1e-15:
        raise SystemExit("singular matrix")
    return [[(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det],
            [(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det],
            [(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det]]


def mul(m, v):
    return [sum(m[r][k] * v[k] for k in range(3)) for r in range(3)]


def units_per_g(cal, range_g):
    units = cal["input_units"]
    if units == "g":
        return 1.0
    if units == "mps2":
        return G
    if units == "counts":
        return 32768.0 / range_g
    raise SystemExit(f"cannot compare input_units {units!r}")


def main():
    args = sys.argv[1:]
    range_g, factor = 2.0, 2.5
    if "--range-g" in args:
        i = args.index("--range-g"); range_g = float(args[i + 1]); del args[i:i + 2]
    if "--factor" in args:
        i = args.index("--factor"); factor = float(args[i + 1]); del args[i:i + 2]
    result = json.load(open(args[0]))
    cal = result.get("calibration", result)
    truth = json.load(open(args[1]))
    if truth["input_units"] != "g":
        raise SystemExit("the feeder's truth must be in g")
    mt_inv = inverse3(truth["matrix"])
    scale = units_per_g(cal, range_g)
    n = 2000
    total = 0.0
    worst = 0.0
    for k in range(n):
        # Fibonacci sphere, as calib::fibonacci_sphere
        z = 1 - 2 * (k + 0.5) / n
        r = math.sqrt(1 - z * z)
        phi = k * math.pi * (3 - math.sqrt(5))
        f = [G * r * math.cos(phi), G * r * math.sin(phi), G * z]
        p_g = [x + b for x, b in zip(mul(mt_inv, f), truth["bias"])]
        p = [x * scale for x in p_g]
        a = mul(cal["matrix"], [x - b for x, b in zip(p, cal["bias"])])
        err_mg = math.dist(a, f) / G * 1000
        total += err_mg * err_mg
        worst = max(worst, err_mg)
    rms = math.sqrt(total / n)
    predicted = cal.get("quality", {}).get("predicted_rms_error_mg")
    print(f"achieved RMS error {rms:.3f} mg (max {worst:.3f} mg) over {n} directions; "
          f"predicted {predicted if predicted is not None else 'unbounded'} mg; "
          f"{cal['quality']['orientations']} orientations")
    if predicted is None:
        raise SystemExit("FAIL: the calibration reports no predicted error")
    limit = factor * predicted + 0.5
    if rms > limit:
        raise SystemExit(f"FAIL: achieved {rms:.3f} mg > {factor} x predicted + 0.5 = {limit:.3f} mg")
    print(f"PASS: within {factor} x predicted + 0.5 mg = {limit:.3f} mg")


main()
