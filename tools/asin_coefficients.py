#!/usr/bin/env python3
"""Derive the polynomial classify/dtw.py evaluates the arc sine by.

asin(t) = t + t u P(u) with u = t^2; for 0 <= t <= 1/2, u lies in [0, 1/4].
P is interpolated at the 13 Chebyshev nodes of [0, 1/4], in exact rational
arithmetic from its Taylor series (90 terms: exact far beyond double
precision there), so the only rounding is that of the printed coefficients.
Interpolation at Chebyshev nodes comes within a small factor of the best
polynomial of its degree: 13 terms keep the arc cosine within one unit in
the last place of the C library's, where the Taylor series needs 22.

Usage: python3 tools/asin_coefficients.py  (prints the tuple for dtw.py)
"""
from __future__ import annotations

import math
from fractions import Fraction

TERMS = 13
TAYLOR_TERMS = 90


def taylor_p(u: Fraction) -> Fraction:
    """P(u) = sum_{n >= 1} C(2n, n) / (4^n (2n + 1)) u^(n - 1), to far beyond double precision."""
    total = Fraction(0)
    power = Fraction(1)
    for n in range(1, TAYLOR_TERMS):
        total += Fraction(math.comb(2 * n, n), 4 ** n * (2 * n + 1)) * power
        power *= u
    return total


def coefficients(terms: int = TERMS) -> tuple:
    """P's interpolating polynomial at the Chebyshev nodes of [0, 1/4], lowest degree first."""
    nodes = [Fraction(0.125 + 0.125 * math.cos(math.pi * (k + 0.5) / terms)) for k in range(terms)]
    newton = [taylor_p(u) for u in nodes]
    for order in range(1, terms):  # divided differences
        for i in range(terms - 1, order - 1, -1):
            newton[i] = (newton[i] - newton[i - 1]) / (nodes[i] - nodes[i - order])
    poly = [Fraction(0)] * terms
    for i in range(terms - 1, -1, -1):  # Horner on the Newton form, into monomials
        shifted = [Fraction(0)] * terms
        for degree in range(terms - 1):
            shifted[degree + 1] += poly[degree]
            shifted[degree] -= poly[degree] * nodes[i]
        shifted[0] += newton[i]
        poly = shifted
    return tuple(float(c) for c in poly)


if __name__ == '__main__':
    print('(' + ',\n '.join(repr(c) for c in coefficients()) + ')')
