"""Torsion-spring rate, eq. (6.2): k = E d⁴ / (64 D N_a), N_a = N + L / (3π d) (Table 6.2).

The paper states k = 1.2005 N·m/rad for Table 6.2; the formula as printed gives about 1.164. The readings
below are the ones a reader might have used instead; ``solve_for`` finds the single input that would
reproduce a given rate.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from scipy.optimize import brentq

INCH = 0.0254
"""m per inch: McMaster specifies its springs in inches."""


@dataclass(frozen=True)
class TorsionSpring:
    """Table 6.2 in SI units: E (Pa), wire diameter d, mean coil diameter D, body coils N, leg length L (m)."""

    youngs_modulus: float
    wire_diameter: float
    mean_diameter: float
    coils: float
    leg_length: float


@dataclass(frozen=True)
class RateReading:
    """One way of evaluating (6.2): its name and the rate it gives (N·m/rad)."""

    name: str
    rate: float


def active_coils(s: TorsionSpring, end_diameter: float | None = None, legs: float = 1.0) -> float:
    """N_a = N + legs·L / (3π d_end); ``end_diameter`` defaults to the wire diameter as printed."""
    d_end = s.wire_diameter if end_diameter is None else end_diameter
    return s.coils + legs * s.leg_length / (3 * math.pi * d_end)


def spring_rate(s: TorsionSpring, constant: float = 64.0, coil_diameter: float | None = None,
                active: float | None = None) -> float:
    """Eq. (6.2), k = E d⁴ / (constant · D · N_a) in N·m/rad (constant 64 as printed)."""
    n_a = active_coils(s) if active is None else active
    diameter = s.mean_diameter if coil_diameter is None else coil_diameter
    return s.youngs_modulus * s.wire_diameter**4 / (constant * diameter * n_a)


def readings(s: TorsionSpring) -> list[RateReading]:
    """(6.2) as printed beside the variants a reader might have used.

    Shigley's k' = d⁴E / (10.8 D N_a) (N·m per turn, 10.8 = 10.18 + coil friction) is divided by 2π for
    N·m/rad; its end correction is N_e = (L1 + L2) / (3π D) with the coil diameter D, not the wire d.
    """
    two_pi = 2 * math.pi
    d, big_d = s.wire_diameter, s.mean_diameter
    return [
        RateReading("(6.2) as printed: 64, N_a = N + L/(3πd)", spring_rate(s)),
        RateReading("no end correction: N_a = N", spring_rate(s, active=s.coils)),
        RateReading("end correction with coil D: N_a = N + L/(3πD)", spring_rate(s, active=active_coils(s, big_d))),
        RateReading("two legs with coil D: N_a = N + 2L/(3πD)", spring_rate(s, active=active_coils(s, big_d, 2.0))),
        RateReading("two legs with wire d: N_a = N + 2L/(3πd)", spring_rate(s, active=active_coils(s, d, 2.0))),
        RateReading("Shigley 10.8 per turn ÷ 2π, N_a as printed", spring_rate(s, constant=10.8 * two_pi)),
        RateReading("Shigley 10.2 per turn ÷ 2π, N_a as printed", spring_rate(s, constant=10.2 * two_pi)),
        RateReading("Shigley 10.8, N_e with coil D", spring_rate(s, 10.8 * two_pi, active=active_coils(s, big_d, 2.0))),
        RateReading("outer diameter D + d for D", spring_rate(s, coil_diameter=big_d + d)),
        RateReading("inner diameter D − d for D", spring_rate(s, coil_diameter=big_d - d)),
        RateReading("wire d = 0.115 in (2.921 mm, which 2.9 mm rounds), as printed otherwise",
                    spring_rate(replace(s, wire_diameter=0.115 * INCH))),
    ]


def solve_for(s: TorsionSpring, field: str, target: float) -> float:
    """The value of one Table 6.2 input (all others kept) at which (6.2) as printed gives ``target``."""
    names = {f.name for f in fields(TorsionSpring)}
    if field not in names:
        raise ValueError(f"unknown spring field {field!r}; one of {sorted(names)}")
    base = getattr(s, field)

    def gap(x: float) -> float:
        return spring_rate(replace(s, **{field: x})) - target

    return brentq(gap, base * 0.2, base * 5.0, xtol=base * 1e-12)
