#!/usr/bin/env python3
"""Writes the EAM seed inputs of FuzzEAMFiles: small synthetic potentials (smooth made-up
functions, not a real metal) in the three formats, each prefixed by the byte that selects the
format ('0' funcfl, '1' setfl, '2' Finnis-Sinclair; the target takes it modulo 3).
Usage: make_eam_seeds.py DIRECTORY"""
import math
import os
import sys


def values(n, f):
    out = []
    for k in range(0, n, 5):
        out.append(" ".join("%.8e" % f(i) for i in range(k, min(n, k + 5))))
    return "\n".join(out) + "\n"


NRHO, DRHO, NR, DR, CUT = 40, 0.05, 40, 0.125, 4.875


def embed(i):
    return -math.sqrt(i * DRHO + 1e-3)


def dens(i):
    r = i * DR
    return math.exp(-r) * (CUT - r) ** 2 / CUT ** 2


def zfun(i):
    r = i * DR
    return 3.0 * (CUT - r) ** 2 / CUT ** 2


def rphi(i):
    r = i * DR
    return 2.0 * math.exp(-2 * r) * (CUT - r) ** 2


def funcfl():
    text = "synthetic funcfl seed\n29 63.55 3.615 fcc\n"
    text += "%d %.6e %d %.6e %.6e\n" % (NRHO, DRHO, NR, DR, CUT)
    return text + values(NRHO, embed) + values(NR, zfun) + values(NR, dens)


def setfl(elements, fs=False):
    text = "synthetic\nseed\nfile\n%d %s\n" % (len(elements), " ".join(elements))
    text += "%d %.6e %d %.6e %.6e\n" % (NRHO, DRHO, NR, DR, CUT)
    for a, name in enumerate(elements):
        text += "%d %.4f %.4f fcc\n" % (29 + a, 63.55 + a, 3.6 + 0.1 * a)
        text += values(NRHO, lambda i: embed(i) * (1 + 0.1 * a))
        for b in (range(len(elements)) if fs else [a]):
            text += values(NR, lambda i: dens(i) * (1 + 0.05 * (a + b)))
    for a in range(len(elements)):
        for b in range(a + 1):
            text += values(NR, lambda i: rphi(i) * (1 + 0.02 * (a + b)))
    return text


def main():
    directory = sys.argv[1]
    seeds = {
        "funcfl.eam": "0" + funcfl(),
        "setfl-one.eam.alloy": "1" + setfl(["Cu"]),
        "setfl-two.eam.alloy": "1" + setfl(["Cu", "Ni"]),
        "fs-two.eam.fs": "2" + setfl(["Cu", "Zr"], fs=True),
        "funcfl-short.eam": "0" + funcfl()[:400],
    }
    for name, text in seeds.items():
        with open(os.path.join(directory, name), "w") as out:
            out.write(text)


if __name__ == "__main__":
    main()
