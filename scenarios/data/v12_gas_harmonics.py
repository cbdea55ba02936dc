#!/usr/bin/env python3
"""Tangential-pressure harmonics of scenarios/genset_v12_gas.json (estimated, not measured).

A single-zone cylinder-pressure model of a lean-burn, turbocharged, spark-ignited gas engine
(bore 190 mm, stroke 220 mm, con-rod 440 mm, four-stroke), with illustrative values chosen by the
author of the scenario, not a manufacturer's data:

  - compression ratio 12.5, charge pressure 4.0 bar absolute at inlet-valve closing (taken at
    BDC), exhaust back pressure 3.4 bar (the gas-exchange strokes at constant pressure);
  - polytropic exponent 1.33 for compression and expansion (one value, no heat-loss model);
  - heat release by a Wiebe function x_b = 1 − exp(−6.9·((θ − θ_s)/Δθ)^3), spark θ_s = −14°,
    duration Δθ = 50°, the heat per cycle scaled so that p_mi = 23.5 bar (a 2 MW class gas engine
    at 1500 rpm runs at about p_me = 20–22 bar, friction adds about 1.5–2 bar);
  - first law dp/dθ = ((n − 1)·dQ/dθ − n·p·dV/dθ)/V.

Outputs the peak pressure, p_mi and the harmonics p_q, φ_q of the tangential pressure
p_t(θ) = (p(θ) − p_crankcase)·(dx/dθ)/r over 0.5 … 12 in the convention of
docs/scenario-format.md (p_t(θ) = Σ p_q cos(qθ + φ_q), θ from firing TDC).
Run: python3 scenarios/data/v12_gas_harmonics.py
"""
import cmath
import math

BORE, STROKE, CONROD = 0.190, 0.220, 0.440
EPS, P_IVC, P_EXH, P_CC = 12.5, 4.0e5, 3.4e5, 1.0e5
N_POLY, SPARK, DURATION, PMI_TARGET = 1.33, -14.0, 50.0, 23.5e5
STEPS = 7200  # per 720°, 0.1°

r, lam = STROKE / 2, STROKE / 2 / CONROD
area = math.pi * BORE**2 / 4
v_s = area * STROKE
v_c = v_s / (EPS - 1)


def x(theta):  # piston travel from TDC (docs/references.md §4.1)
    s = math.sin(theta)
    return r * (1 - math.cos(theta)) + CONROD * (1 - math.sqrt(1 - lam * lam * s * s))


def dxdt(theta):
    s, c = math.sin(theta), math.cos(theta)
    return r * (s + lam * s * c / math.sqrt(1 - lam * lam * s * s))


def wiebe_rate(deg):  # dx_b/dθ [1/deg]
    if deg < SPARK or deg > SPARK + DURATION:
        return 0.0
    u = (deg - SPARK) / DURATION
    return 6.9 * 3 * u * u / DURATION * math.exp(-6.9 * u**3)


def cycle(q_total):
    """Pressure at θ = −180° … +180° (closed part), degrees, 0.1° steps (RK2)."""
    h = 720.0 / STEPS
    theta = -180.0
    p = P_IVC
    out = []
    while theta < 180.0 - 1e-9:
        out.append((theta, p))

        def f(deg, pr):
            t = math.radians(deg)
            v = v_c + area * x(t)
            dv = area * dxdt(t) * math.pi / 180  # per degree
            return ((N_POLY - 1) * q_total * wiebe_rate(deg) - N_POLY * pr * dv) / v

        k1 = f(theta, p)
        k2 = f(theta + h, p + h * k1)
        p += 0.5 * h * (k1 + k2)
        theta += h
    return out


def full_trace(q_total):
    """p(θ) over the cycle θ ∈ [−360°, 360°) from firing TDC, STEPS samples."""
    closed = dict((round(t * 10), p) for t, p in cycle(q_total))
    trace = []
    for i in range(STEPS):
        deg = -360.0 + 720.0 * i / STEPS
        k = round(deg * 10)
        if -1800 <= k < 1800:
            trace.append(closed[k])
        elif deg >= 180.0:
            trace.append(P_EXH)  # exhaust stroke
        else:
            trace.append(P_IVC)  # intake stroke (θ < −180°)
    return trace


def pmi(trace):
    w = 0.0
    for i, p in enumerate(trace):
        t = math.radians(-360.0 + 720.0 * i / STEPS)
        w += p * area * dxdt(t) * math.radians(720.0 / STEPS)
    return w / v_s


lo, hi = 1.0e3, 1.0e5
for _ in range(60):  # bisection on the heat per cycle [J]
    mid = 0.5 * (lo + hi)
    if pmi(full_trace(mid)) < PMI_TARGET:
        lo = mid
    else:
        hi = mid
trace = full_trace(0.5 * (lo + hi))
print(f"heat per cycle {0.5 * (lo + hi):.1f} J, p_mi {pmi(trace) / 1e5:.3f} bar, "
      f"peak {max(trace) / 1e5:.1f} bar at "
      f"{-360 + 720 * trace.index(max(trace)) / STEPS:.1f}° after TDC")
pt = []
for i, p in enumerate(trace):
    t = math.radians(-360.0 + 720.0 * i / STEPS)
    pt.append((p - P_CC) * dxdt(t) / r)
print("order amplitude_bar phase_deg")
for k in range(1, 25):
    q = k / 2
    c = sum(v * cmath.exp(-1j * q * math.radians(-360.0 + 720.0 * i / STEPS))
            for i, v in enumerate(pt)) * 2 / STEPS
    # p_t = Σ Re(c e^{iqθ}) = Σ |c| cos(qθ + arg c)
    print(f"{q:4.1f} {abs(c) / 1e5:7.3f} {math.degrees(cmath.phase(c)):8.1f}")
