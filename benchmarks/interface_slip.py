"""Where the discrete viscous term puts a rigid body's no-slip surface: steady shear over a rigid half-space
(docs/method.md, Viscous term: the interface's no-slip plane).

    python benchmarks/interface_slip.py [--ratios 1 3 10 …] [--schemes WHM WAM] [--directions 1,0 2,1 1,1] [--markdown]

A lattice of spacing Δx fills the plane; the particles below y = 0 (midway between two rows of the lattice)
are a body at rest, those above y = Y a body moving at u = 1, those between are fluid. The phase colour is
smoothed and blended into a viscosity per particle as in the step (Eq. 6, and Eq. 7 or 8), every pair takes
the harmonic mean of Eq. (16), and the viscous term is the solver's own pair term (``operators.viscous_pair``,
either form). The steady flow u = (u(y), 0) makes every fluid particle's viscous force zero; its velocity is
solved for directly (the y-equation is the pressure's, v = 0 by continuity). Far from both bodies the
profile is linear, u = (y − δ)/(Y − 2δ): δ is how far into the fluid the no-slip plane of each body lies.
δ > 0: the body acts as if it were thicker by δ; δ < 0: the fluid slips along it.

The lattice direction (p, q) along the interface sets its orientation: (1, 0) is a lattice row, (1, 1) the
diagonal, (2, 1) in between. A disc meets every orientation along its surface; its hydrodynamic radius
moves by about δ, i.e. by δ/(D/Δx) D.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

GAP = 24.0  # fluid gap between the two bodies, in Δx (the linear part is fitted at least 8 Δx from each)
BODY = 6.0  # thickness of each body's layer kept, in Δx (beyond the 3 h support of the coarsest pair sum)


def strip_rows(p: int, q: int):
    """The rows of the unit square lattice parallel to the lattice vector (p, q), rotated onto the x-axis:
    their heights (spacing 1/L), the x-offset of each row's first site, the period L = |(p, q)| and the
    height of the upper body's surface (midway between two rows, like y = 0)."""
    g = math.gcd(p, q)
    p, q = p // g, q // g
    period = math.hypot(p, q)
    spacing = 1.0 / period
    below = round(BODY / spacing)  # rows of the lower body; y = 0 lies midway between two rows
    n_rows = 2 * below + round(GAP / spacing)
    rows = []
    # site (n, m) of the lattice has height (−q n + p m)/L and abscissa (p n + q m)/L
    for k in range(n_rows):
        # find one site at height k/L: −q n + p m = k (p, q coprime)
        n, m = _solve_bezout(p, q, k)
        x0 = (p * n + q * m) / period
        rows.append(((k - below + 0.5) * spacing, x0 % period))
    return rows, period, round(GAP / spacing) * spacing


def _solve_bezout(p: int, q: int, k: int):
    """Integers n, m with −q n + p m = k."""
    # extended Euclid on (p, q): a p + b q = 1
    def ext(a, b):
        if b == 0:
            return 1, 0
        x, y = ext(b, a % b)
        return y, x - (a // b) * y
    a, b = ext(p, q)
    # −q n + p m = k  <=  m = a k, n = −b k  (p a k + q b k = k)
    return -b * k, a * k


def no_slip_plane(form: str, scheme: str, ratio: float, direction=(1, 0), h_ratio: float = 1.0) -> tuple[float, float]:
    """δ/Δx of the lower and the upper body for the given viscous form ('stress' | 'laplacian'), blend
    ('WHM' | 'WAM') and viscosity ratio μ_s/μ_f; Δx = 1, μ_f = 1."""
    from isphcli.sph.kernels import quintic_dwdr
    from isphcli.sph.operators import (VISCOUS_LAPLACIAN, VISCOUS_STRESS, density_and_colour_pair,
                                       density_and_colour_self, eta_squared, laplacian_factor, viscous_pair)
    from isphcli.sph.properties import WAM, WHM, blend

    rows, period, top = strip_rows(*direction)
    h = h_ratio
    y = np.array([r[0] for r in rows])
    x0 = np.array([r[1] for r in rows])
    solid = (y < 0.0) | (y > top)
    reach = math.ceil(3.0 * h / period) + 2
    images = np.arange(-reach, reach + 1) * period
    n = y.size

    def pairs(k):
        for neighbour in range(n):
            dy = y[k] - y[neighbour]
            if abs(dy) >= 3.0 * h:
                continue
            for s in images:
                dx = x0[k] - (x0[neighbour] + s)
                r = math.hypot(dx, dy)
                if 0.0 < r < 3.0 * h:
                    yield neighbour, dx, dy, r

    # number density and the Shepard-smoothed colour (Eq. 6) per row
    colour = solid.astype(float)
    psi = np.empty(n)
    chat = np.empty(n)
    for k in range(n):
        s, num, den = density_and_colour_self(colour[k], h)
        for neighbour, dx, dy, r in pairs(k):
            s, num, den = density_and_colour_pair(r, h, colour[neighbour], s, num, den)
        psi[k] = s
        chat[k] = num / den
    code = WHM if scheme == "WHM" else WAM
    mu = np.array([blend(c, float(ratio), 1.0, code) for c in chat])
    mu_base = min(1.0, float(ratio))
    eta2 = eta_squared(h)
    form_code = VISCOUS_STRESS if form == "stress" else VISCOUS_LAPLACIAN  # bodies at rest: body_relative is laplacian

    # steady x-momentum of the fluid rows: Σ_l C_kl (u_k − u_l) = 0, C_kl the pair term per unit u_kl
    fluid = np.flatnonzero(~solid)
    where = {k: a for a, k in enumerate(fluid)}
    A = np.zeros((fluid.size, fluid.size))
    b = np.zeros(fluid.size)
    u_body = np.where(y > top, 1.0, 0.0)
    for a, k in enumerate(fluid):
        for neighbour, dx, dy, r in pairs(k):
            fx, _ = viscous_pair(1.0 / psi[neighbour], mu[k], mu[neighbour], mu_base, form_code,
                                 laplacian_factor(quintic_dwdr(r, h) / r, r * r, eta2), 1.0, dx, dy, 1.0, 0.0, 0.0)
            A[a, a] += fx
            if neighbour in where:
                A[a, where[neighbour]] -= fx
            else:
                b[a] += fx * u_body[neighbour]
    u = np.linalg.solve(A, b)
    yf = y[fluid]
    middle = (yf > 8.0) & (yf < top - 8.0)
    slope, intercept = np.polyfit(yf[middle], u[middle], 1)
    return -intercept / slope, top - (1.0 - intercept) / slope


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ratios", type=float, nargs="+", default=[1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0])
    parser.add_argument("--schemes", nargs="+", default=["WHM", "WAM"], choices=["WHM", "WAM"])
    parser.add_argument("--directions", nargs="+", default=["1,0", "2,1", "1,1"])
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args(argv)
    directions = [tuple(int(v) for v in d.split(",")) for d in args.directions]
    head = ["scheme", "λ_μ", "form"] + [f"δ/Δx along ({p},{q})" for p, q in directions] + ["mean"]
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
    else:
        print("  ".join(f"{c:>16s}" for c in head))
    for scheme in args.schemes:
        for ratio in args.ratios:
            for form in ("laplacian", "stress"):
                d = [no_slip_plane(form, scheme, ratio, dr)[0] for dr in directions]
                cells = [scheme, f"{ratio:g}", form] + [f"{v:+.4f}" for v in d] + [f"{np.mean(d):+.4f}"]
                if args.markdown:
                    print("| " + " | ".join(cells) + " |")
                else:
                    print("  ".join(f"{c:>16s}" for c in cells))


if __name__ == "__main__":
    main()
