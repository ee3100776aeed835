"""Reference data of ten Cate, Nieuwstad, Derksen & Van den Akker, Phys. Fluids 14 (2002) 4012: one sphere
settling under gravity in a closed box, their experiments E1–E4 (PIV), the three-dimensional settling benchmark.

``BOX``, ``SPHERE_*``, ``RELEASE_*`` and ``FLUIDS``: the case parameters as the paper gives them (SI units).
``FLUIDS[case].u_inf`` is the paper's unbounded terminal speed from the Abraham drag correlation and ``reynolds``
its Reynolds number ρ_f u∞ d/μ_f: neither was measured in the box.
``SPEED`` and ``GAP``: the measured sphere speed u(t) [m/s, positive downwards] and the gap h(t) [m] between the
sphere and the bottom, per case, from the paper's Fig. 5 as digitised in public repositories (named at each table).
``MEASURED_PLATEAU``: the maximum of each measured speed curve, the speed the walls let the sphere reach; each is
below that case's u∞. ``SEDFOAM_E1_*`` and ``LETHE_E4_SPEED``: independent digitisations of two of the cases, the
measure of the digitisation's own spread. ``docs/space3d_reference.md`` lists the sources and what was searched.

The digitised values are rounded to 1e-4 s, 1e-5 m/s and 1e-4 d (all well below the digitisations' own
uncertainty); where a source has two points at one time (after that rounding, on a near-vertical stretch of the
curve), the table holds their mean, so every curve's times increase strictly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# the paper's set-up (SI units)
BOX = (0.100, 0.100, 0.160)  # width, depth, height [m]; closed on every side, gravity along the height
SPHERE_DIAMETER = 0.015  # d [m]
SPHERE_DENSITY = 1120.0  # ρ_s [kg/m³]
RELEASE_CENTRE_HEIGHT = 0.1275  # the centre above the bottom at release [m], the sphere at rest
RELEASE_GAP = RELEASE_CENTRE_HEIGHT - 0.5 * SPHERE_DIAMETER  # 0.120 m = 8 d between the sphere and the bottom


@dataclass(frozen=True)
class Fluid:
    case: str
    density: float  # ρ_f [kg/m³]
    viscosity: float  # μ_f [Pa s]
    reynolds: float  # the paper's Re = ρ_f u∞ d / μ_f
    u_inf: float  # the paper's unbounded terminal speed [m/s] (Abraham drag correlation), not a measurement


FLUIDS = {
    "E1": Fluid("E1", 970.0, 0.373, 1.5, 0.038),
    "E2": Fluid("E2", 965.0, 0.212, 4.1, 0.060),
    "E3": Fluid("E3", 962.0, 0.113, 11.6, 0.091),
    "E4": Fluid("E4", 960.0, 0.058, 31.9, 0.128),
}
CASES = tuple(FLUIDS)


def reynolds(case: str, speed: float) -> float:
    """ρ_f u d / μ_f of a speed u [m/s] in the fluid of ``case``."""
    fluid = FLUIDS[case]
    return fluid.density * speed * SPHERE_DIAMETER / fluid.viscosity


# Fig. 5a of the paper (the measured trajectories), as digitised in the public repository comphy-lab/basilisk-C,
# basilisk-wiki/sandbox/ghigo/src/test-particle/data/tenCate2002/tenCate2002-fig5a-Re{1p5,4p1,11p6,31p9}.csv
# (commits c3169243fb5004ecefad1fa1ae91c3f9f27b5673 for Re 1.5, 4.1, 31.9 and
# 96c53ce7610255a9a74006b7a8bb3b31a6134332 for Re 11.6): two columns, t [s] and the gap h/d (the repository
# compares them with its centre height / d − 1/2). The gap in metres is h = d · (h/d), d = 0.015 m.
# These curves start 0.13–0.18 d above the release gap of 8 d (their first points, at 0.01–0.1 s, lie at
# 8.13–8.18 d), an offset of the digitisation: the independent digitisation of E1 below starts at 8.02 d.
_FIG5A_H_OVER_D = {
    "E1": (
        (0.1020, 8.1814), (0.2090, 8.0322), (0.2830, 7.8831), (0.3570, 7.7010), (0.4557, 7.5188), (0.5214, 7.2871),
        (0.6118, 7.1049), (0.6776, 6.9724), (0.7352, 6.8399), (0.8256, 6.6082), (0.8913, 6.4095), (1.0064, 6.1777),
        (1.0969, 5.9789), (1.2000, 5.8915), (1.5000, 5.1072), (1.6000, 4.8653), (1.7000, 4.7401), (1.8000, 4.5566),
        (1.9000, 4.0893), (2.0000, 3.8390), (2.1000, 3.6555), (2.2000, 3.4719), (2.3000, 3.2216), (2.4000, 3.1048),
        (2.5000, 2.7460), (2.6000, 2.4540), (2.9000, 1.7865), (2.9795, 1.5910), (3.1000, 1.3860), (3.2000, 1.2108),
        (3.3000, 0.9855), (3.4000, 0.7853), (3.4730, 0.5972), (3.5553, 0.4646), (3.6706, 0.3485), (3.7776, 0.2158),
        (3.9178, 0.1656), (4.0167, 0.1322), (4.1239, 0.1317),
    ),
    "E2": (
        (0.0112, 8.1322), (0.1018, 8.0492), (0.1840, 7.8505), (0.2497, 7.6684), (0.3154, 7.4698), (0.3811, 7.2546),
        (0.4550, 7.0394), (0.5125, 6.8243), (0.5781, 6.5596), (0.6520, 6.3114), (0.7258, 6.0466), (0.8000, 5.8081),
        (1.0000, 4.9571), (1.1000, 4.6150), (1.2000, 4.2896), (1.3000, 3.7973), (1.4000, 3.5971), (1.5000, 3.1131),
        (1.6000, 2.7210), (1.9000, 1.6697), (2.0000, 1.3360), (2.1000, 0.8437), (2.2000, 0.5433), (2.2767, 0.2716),
        (2.3672, 0.1059), (2.4908, 0.0724),
    ),
    "E3": (
        (0.0112, 8.1652), (0.1100, 7.9995), (0.1674, 7.7844), (0.2412, 7.5031), (0.2986, 7.2219), (0.3477, 6.9572),
        (0.3969, 6.7587), (0.5525, 5.9481), (0.6098, 5.6504), (0.6507, 5.3857), (0.6998, 5.0715), (0.7407, 4.8564),
        (0.7816, 4.6083), (0.8061, 4.4099), (0.8470, 4.2279), (1.0108, 3.3843), (1.0436, 3.2023), (1.0762, 2.9542),
        (1.1171, 2.6896), (1.1581, 2.5076), (1.2072, 2.2099), (1.2316, 1.9619), (1.2808, 1.7468), (1.4527, 0.8700),
        (1.4936, 0.6054), (1.5180, 0.3574), (1.5673, 0.1753), (1.6000, 0.0264),
    ),
    "E4": (
        (0.0112, 8.1487), (0.0934, 7.9666), (0.1674, 7.7679), (0.2247, 7.4536), (0.2656, 7.2220), (0.2900, 6.9905),
        (0.3227, 6.7921), (0.4700, 5.9319), (0.4780, 5.7336), (0.4941, 5.4360), (0.5432, 5.1878), (0.5759, 4.9728),
        (0.6167, 4.6751), (0.6495, 4.5097), (0.6574, 4.2948), (0.7881, 3.3521), (0.8043, 3.1372), (0.8370, 2.9387),
        (0.8615, 2.7237), (0.9106, 2.4425), (0.9267, 2.1945), (0.9512, 2.0291), (0.9674, 1.7977), (1.0980, 0.8219),
        (1.1142, 0.5904), (1.1470, 0.4085), (1.1632, 0.2431), (1.1877, 0.0447),
    ),
}

# Fig. 5b of the paper (the measured settling speeds), as digitised in the same repository and folder,
# tenCate2002-fig5b-Re{1p5,4p1,11p6,31p9}.csv (commits 96c53ce7610255a9a74006b7a8bb3b31a6134332 for Re 1.5, 4.1,
# 31.9 and c3169243fb5004ecefad1fa1ae91c3f9f27b5673 for Re 11.6): t [s] and the vertical velocity v [m/s],
# negative downwards; the speed is u = −v. Merged (mean of two points at one time): E3 at 0.1463 s, E4 at 0.1354,
# 1.1767 and 1.2000 s.
_FIG5B_VELOCITY = {
    "E1": (
        (0.0704, -0.01226), (0.1042, -0.02063), (0.1608, -0.02340), (0.2042, -0.02577), (0.2661, -0.02872),
        (0.3132, -0.03076), (0.4000, -0.03141), (0.5000, -0.03303), (0.6000, -0.03437), (0.7000, -0.03559),
        (0.8000, -0.03559), (0.9000, -0.03613), (1.0000, -0.03640), (1.1042, -0.03638), (1.1704, -0.03702),
        (1.5000, -0.03649), (1.6000, -0.03680), (1.7000, -0.03653), (1.8000, -0.03653), (1.9000, -0.03653),
        (2.0000, -0.03653), (2.1000, -0.03653), (2.2000, -0.03653), (2.3000, -0.03694), (2.4000, -0.03694),
        (2.5000, -0.03695), (2.5577, -0.03549), (2.9000, -0.03572), (3.0000, -0.03491), (3.1000, -0.03424),
        (3.2000, -0.03303), (3.3000, -0.03181), (3.4000, -0.02939), (3.5127, -0.02638), (3.5556, -0.02313),
        (3.6000, -0.02264), (3.6619, -0.01791), (3.7042, -0.01512), (3.7587, -0.01288), (3.8000, -0.01078),
        (3.9000, -0.00660), (3.9619, -0.00394), (4.0127, -0.00421), (4.0635, -0.00184), (4.1228, -0.00184),
    ),
    "E2": (
        (0.0834, -0.02677), (0.1129, -0.03022), (0.1426, -0.03405), (0.1754, -0.03809), (0.2350, -0.04194),
        (0.2842, -0.04573), (0.3330, -0.04931), (0.4054, -0.05263), (0.4772, -0.05543), (0.5762, -0.05699),
        (0.6717, -0.05806), (0.7603, -0.05802), (0.9992, -0.05749), (1.0999, -0.05666), (1.1983, -0.05689),
        (1.3028, -0.05682), (1.3897, -0.05702), (1.4983, -0.05715), (1.5837, -0.05768), (1.6879, -0.05799),
        (1.8529, -0.05936), (1.9484, -0.05949), (2.0440, -0.05811), (2.1308, -0.05618), (2.1855, -0.05258),
        (2.2166, -0.04975), (2.2600, -0.04547), (2.2676, -0.04160), (2.2880, -0.03717), (2.3161, -0.03480),
        (2.3306, -0.03064), (2.3414, -0.02676), (2.3653, -0.02367), (2.3740, -0.01901), (2.3816, -0.01274),
        (2.4174, -0.01005), (2.4261, -0.00643), (2.4695, -0.00318),
    ),
    "E3": (
        (0.0050, -0.00913), (0.0165, -0.01684), (0.0339, -0.02550), (0.0554, -0.02936), (0.0985, -0.03544),
        (0.1130, -0.04062), (0.1332, -0.04414), (0.1463, -0.05097), (0.2019, -0.05751), (0.2331, -0.06243),
        (0.2592, -0.06586), (0.2939, -0.06949), (0.3504, -0.07281), (0.3928, -0.07670), (0.5588, -0.08184),
        (0.6544, -0.08294), (0.7499, -0.08440), (0.8324, -0.08509), (1.0117, -0.08657), (1.0973, -0.08679),
        (1.1928, -0.08688), (1.2884, -0.08696), (1.4329, -0.08486), (1.5208, -0.08200), (1.5381, -0.07441),
        (1.5437, -0.07817), (1.5651, -0.07044), (1.5827, -0.06640), (1.5958, -0.06101), (1.6036, -0.05722),
        (1.6048, -0.05054), (1.6093, -0.04345), (1.6181, -0.02556), (1.6191, -0.03560), (1.6295, -0.01713),
        (1.6314, -0.01084),
    ),
    "E4": (
        (0.0677, -0.03785), (0.0804, -0.04784), (0.0931, -0.05073), (0.1101, -0.05809), (0.1354, -0.06375),
        (0.1524, -0.06782), (0.1788, -0.07529), (0.1862, -0.07965), (0.2116, -0.08386), (0.2423, -0.08669),
        (0.2540, -0.09095), (0.2624, -0.09411), (0.2794, -0.09700), (0.3000, -0.09896), (0.5000, -0.11420),
        (0.6000, -0.11865), (0.7000, -0.11987), (0.7788, -0.11882), (0.8296, -0.12276), (0.9989, -0.12329),
        (1.1423, -0.11928), (1.1661, -0.11581), (1.1767, -0.11093), (1.1788, -0.10445), (1.1852, -0.09910),
        (1.1937, -0.10147), (1.2000, -0.08287),
    ),
}

# (t [s], u [m/s]); the first point is the release at rest (the paper's initial condition, not digitised)
SPEED = {case: ((0.0, 0.0),) + tuple((t, -v) for t, v in _FIG5B_VELOCITY[case]) for case in CASES}
# (t [s], h [m]), h = d · (h/d)
GAP = {case: tuple((t, SPHERE_DIAMETER * h) for t, h in _FIG5A_H_OVER_D[case]) for case in CASES}

# E1 (Re 1.5) digitised independently in the public repository SedFoam/sedfoam, tutorialsDyM/Py/DATA/
# tenCate2002velocityRe1.5.csv (commit ee138e8fbacf17ab28e9aaa79b394305a785cd0a; t [s], v [m/s] negative
# downwards, its first point repeated, kept once) and tenCate2002displacementRe1.5.csv (commit
# 21171ebca5c5dcb4184f47f1bfdabe18c5cc2efa; t [s], h/d, its second and third points in reverse time order, sorted
# here), both labelled as the experiment there.
_SEDFOAM_E1_VELOCITY = (
    (0.0518, -0.01319), (0.1244, -0.02220), (0.1865, -0.02542), (0.2694, -0.02928), (0.3834, -0.03282),
    (0.5389, -0.03507), (0.7150, -0.03668), (0.9016, -0.03668), (1.0984, -0.03700), (1.5648, -0.03828),
    (1.7409, -0.03764), (1.9482, -0.03764), (2.0933, -0.03764), (2.2694, -0.03764), (2.4352, -0.03764),
    (2.5285, -0.03668), (2.9430, -0.03635), (3.1088, -0.03475), (3.3161, -0.03249), (3.4819, -0.02767),
    (3.5959, -0.02155), (3.6788, -0.01641), (3.7824, -0.01094), (3.9067, -0.00547), (4.0725, -0.00257),
)
_SEDFOAM_E1_H_OVER_D = (
    (0.0844, 8.0220), (0.2328, 7.7938), (0.3601, 7.5445), (0.4664, 7.2531), (0.5939, 6.9411), (0.7424, 6.6503),
    (0.9121, 6.3387), (1.0609, 5.9225), (1.1989, 5.6315), (1.5598, 4.8416), (1.7191, 4.4881), (1.8466, 4.1553),
    (2.0060, 3.7601), (2.1546, 3.4274), (2.3138, 3.0740), (2.4414, 2.7411), (2.5688, 2.4291), (2.9399, 1.7855),
    (3.1312, 1.3071), (3.3223, 0.8704), (3.5025, 0.5590), (3.6616, 0.2891), (3.8308, 0.1447), (4.1054, 0.0849),
)
SEDFOAM_E1_SPEED = ((0.0, 0.0),) + tuple((t, -v) for t, v in _SEDFOAM_E1_VELOCITY)
SEDFOAM_E1_GAP = tuple((t, SPHERE_DIAMETER * h) for t, h in _SEDFOAM_E1_H_OVER_D)

# E4 (Re 31.9): the measured velocity as digitised in the public repository chaos-polymtl/lethe,
# examples/sharp-immersed-boundary/sedimentation-1-particle/ten-cate-E4.dat (commit
# 4ecc174ae682a067e7f7ef76524b697bdd178be2): t [s] and v [cm/s], negative downwards, its own first point the
# release at rest; that file says it was read from a figure of its documentation that shows the experiment,
# to about 0.002 s and 0.02 cm/s. The speed in m/s is u = −v / 100. Merged: the two points at 1.1498 s.
_LETHE_E4_VELOCITY_CM_S = (
    (0.0000, 0.000), (0.0434, -3.309), (0.0553, -3.767), (0.0819, -4.749), (0.0937, -5.047), (0.1085, -5.778),
    (0.1292, -6.212), (0.1381, -6.509), (0.1558, -6.784), (0.1736, -7.515), (0.1854, -7.927), (0.2032, -8.224),
    (0.2475, -9.092), (0.2594, -9.367), (0.2860, -9.687), (0.4665, -11.172), (0.5227, -11.561), (0.5907, -11.881),
    (0.7859, -12.292), (0.8747, -12.315), (0.9575, -12.315), (1.0522, -12.292), (1.0877, -12.087),
    (1.1261, -11.584), (1.1469, -11.264), (1.1498, -10.635), (1.1587, -9.847), (1.1616, -9.092), (1.1646, -7.378),
)
LETHE_E4_SPEED = tuple((t, -v / 100.0) for t, v in _LETHE_E4_VELOCITY_CM_S)


def plateau_speed(curve) -> float:
    """The largest value of a (t, u) curve: for a speed curve of this benchmark the speed the sphere reaches in the
    box before the bottom slows it down."""
    return max(u for _, u in curve)


def interpolate(curve, t):
    """A (t, value) curve read at time(s) ``t`` by linear interpolation between its points; a time outside the
    curve's span is an error, not an extrapolation."""
    times = np.array([p[0] for p in curve], dtype=float)
    values = np.array([p[1] for p in curve], dtype=float)
    at = np.asarray(t, dtype=float)
    if np.any(at < times[0]) or np.any(at > times[-1]):
        raise ValueError(f"t outside the curve's span [{times[0]}, {times[-1]}] s")
    result = np.interp(at, times, values)
    return float(result) if result.ndim == 0 else result


# the measured maximum speeds in the box [m/s], from the digitised Fig. 5b (each below its FLUIDS[case].u_inf)
MEASURED_PLATEAU = {case: plateau_speed(SPEED[case]) for case in CASES}
