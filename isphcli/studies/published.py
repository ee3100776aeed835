"""Published values the reports compare with.

``TABLE1``: Table 1 of Tofighi et al. (2015), single disc descent: the disc centre's height
y_c/D and vertical velocity v_c/√(gD) at one sample time, for the WHM scheme over seven viscosity ratios
and WAM at 100. The sample time itself is not known (a study's `sample_time`, default 30).
``FHJ1994_MIGRATION``: the lateral migration curve of Feng, Hu & Joseph (1994) in plane Couette flow.
``UHLMANN2005_DKT``: two discs settling in a closed channel (drafting, kissing, tumbling), Uhlmann (2005).
``XIA2009_SED``: an ellipse settling in a channel, its path, angle and settling speed, Xia et al. (2009).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Table1Row:
    scheme: str
    viscosity_ratio: float
    y_c: float
    v_c: float


TABLE1 = (
    Table1Row("WHM", 1, 6.6035, -0.3703),
    Table1Row("WHM", 3, 6.8568, -0.3611),
    Table1Row("WHM", 10, 6.9818, -0.3578),
    Table1Row("WHM", 30, 7.0091, -0.3567),
    Table1Row("WHM", 100, 7.0217, -0.3565),
    Table1Row("WHM", 300, 7.0279, -0.3564),
    Table1Row("WHM", 1000, 7.0262, -0.3562),
    Table1Row("WAM", 100, 7.8529, -0.3217),
)

# Feng, Hu & Joseph, J. Fluid Mech. 277 (1994) 271, their migration curve of a disc released at rest at W/4 in
# plane Couette flow (W = 4D, Re = ΔU W/ν = 40): (t ΔU/W, y/W), as digitised from their figure in the public
# repository NaokiHori/EllipsesInFlows (docs/source/examples/case1/data/Feng1994.dat, curve 1)
FHJ1994_MIGRATION = (
    (0.0, 0.2500), (10.0, 0.2963), (20.0, 0.3485), (30.1, 0.3916), (40.0, 0.4234), (50.0, 0.4474),
    (60.0, 0.4643), (70.0, 0.4760), (80.0, 0.4823), (90.0, 0.4873), (100.1, 0.4908), (120.1, 0.4955),
    (140.0, 0.4976), (160.0, 0.4983), (180.0, 0.4991), (200.0, 0.4995),
)

# Uhlmann, J. Comput. Phys. 209 (2005) 448, his two-disc case (configs/dkt_uhlmann.yaml): channel 2 × 6 cm,
# d = 0.25 cm, ρ_s/ρ_f = 1.5, ν = 0.01 cm²/s, g = 981 cm/s². Per disc, (t [s], fall distance below the top
# [cm], lateral offset from the axis [cm]) at every 0.01 s, read by linear interpolation from the curves of his
# Figs. 6a and 7a as digitised in the public repository comphy-lab/basilisk-C
# (basilisk-wiki/sandbox/ghigo/src/test-particle-multicolor/data/Uhlmann2005/). The lateral offsets below
# 0.002 cm are the digitisation's floor. In his run both discs leave the axis to the same side.
UHLMANN2005_DKT = {
    "trailing": (
        (0.01, 1.015, -0.001), (0.02, 1.045, -0.001), (0.03, 1.088, -0.001), (0.04, 1.147, -0.001),
        (0.05, 1.220, -0.001), (0.06, 1.304, -0.001), (0.07, 1.395, -0.000), (0.08, 1.497, -0.000),
        (0.09, 1.605, 0.000), (0.10, 1.720, -0.000), (0.11, 1.844, -0.000), (0.12, 1.980, -0.001),
        (0.13, 2.133, -0.001), (0.14, 2.304, -0.002), (0.15, 2.489, -0.004), (0.16, 2.682, -0.004),
        (0.17, 2.869, -0.002), (0.18, 3.036, 0.003), (0.19, 3.203, 0.010), (0.20, 3.384, 0.021),
        (0.21, 3.561, 0.038), (0.22, 3.764, 0.065), (0.23, 3.935, 0.100), (0.24, 4.119, 0.147),
        (0.25, 4.295, 0.204), (0.26, 4.457, 0.269), (0.27, 4.604, 0.332), (0.28, 4.739, 0.380),
        (0.29, 4.867, 0.399),
    ),
    "leading": (
        (0.01, 1.517, -0.001), (0.02, 1.543, -0.001), (0.03, 1.589, -0.001), (0.04, 1.650, -0.001),
        (0.05, 1.724, -0.001), (0.06, 1.810, -0.001), (0.07, 1.905, -0.000), (0.08, 2.007, -0.000),
        (0.09, 2.117, 0.000), (0.10, 2.231, -0.000), (0.11, 2.344, -0.000), (0.12, 2.464, -0.001),
        (0.13, 2.586, 0.001), (0.14, 2.705, 0.004), (0.15, 2.853, 0.005), (0.16, 2.991, 0.009),
        (0.17, 3.123, 0.014), (0.18, 3.294, 0.026), (0.19, 3.458, 0.040), (0.20, 3.628, 0.067),
        (0.21, 3.812, 0.104), (0.22, 3.990, 0.155), (0.23, 4.161, 0.212), (0.24, 4.328, 0.298),
        (0.25, 4.473, 0.393), (0.26, 4.584, 0.497), (0.27, 4.679, 0.601), (0.28, 4.738, 0.700),
        (0.29, 4.787, 0.786),
    ),
}
# The leading disc of the same case computed by Koblitz, Lovett, Nikiforakis & Henshaw, J. Comput. Phys. 343
# (2017) 414 (overset grids), from their Figs. 10a and 10c as digitised in the same repository
# (data/Koblitz2017/), converted from their units (d and d/u_ref, u_ref = √(π d (ρ_s/ρ_f − 1) g / 2)) to
# (t [s], fall distance [cm], lateral offset [cm]) at every 0.01 s to the end of their curves. Against
# Uhlmann's the fall distances differ by at most 0.04 cm up to 0.23 s and by 0.175 cm at 0.27 s: the spread
# of the two published solutions.
KOBLITZ2017_DKT_LEADING = (
    (0.01, 1.510, 0.001), (0.02, 1.538, 0.000), (0.03, 1.580, -0.000), (0.04, 1.641, -0.001),
    (0.05, 1.716, -0.001), (0.06, 1.803, -0.001), (0.07, 1.901, -0.001), (0.08, 2.008, -0.001),
    (0.09, 2.122, -0.001), (0.10, 2.239, -0.001), (0.11, 2.361, -0.000), (0.12, 2.487, -0.000),
    (0.13, 2.615, 0.001), (0.14, 2.744, 0.004), (0.15, 2.878, 0.007), (0.16, 3.012, 0.010),
    (0.17, 3.155, 0.016), (0.18, 3.318, 0.027), (0.19, 3.489, 0.045), (0.20, 3.668, 0.074),
    (0.21, 3.847, 0.118), (0.22, 4.021, 0.182), (0.23, 4.182, 0.267), (0.24, 4.316, 0.372),
    (0.25, 4.412, 0.491), (0.26, 4.472, 0.611), (0.27, 4.504, 0.720),
)

# the events of the same digitised figures (Fig. 6b for the fall speeds): the fall order inverts (tumbling)
# at 0.280 s where the two fall-distance curves cross; the trailing disc's fall speed peaks at 19.3 cm/s at
# 0.165 s and drops within 0.01 s as it meets the leading one (kissing), whose speed peaks at 18.0 cm/s at
# 0.204 s. Digitised points scatter by about 0.02 cm in position and 0.2 cm/s in speed.
UHLMANN2005_DKT_EVENTS = {
    "length_cm": 0.25, "gravity_cm_s2": 981.0, "tumbling_time_s": 0.280, "kissing_time_s": 0.17,
    "peak_fall_speed_cm_s": {"trailing": 19.3, "leading": 18.0},
    "peak_time_s": {"trailing": 0.165, "leading": 0.204},
}

# Xia, Connington, Rapaka, Yue, Feng & Chen, J. Fluid Mech. 625 (2009) 249, the ellipse of configs/sed.yaml (aspect
# 2, A = 0.1 cm, ρ_s/ρ_f = 1.1, channel 4A, released at rest at 45°): their curves as digitised in the public
# repository fradevita/FEN (test/small_test/immersed_boundary_method/falling_ellipse/xref.txt and vref.txt,
# test/small_test/lagrangian_solid/falling_ellipse/thetaref.txt; labelled "Xia et al. (2009)" there, the figure
# not named), read by linear interpolation: "path" (y/A, x/A) and "angle" (y/A, angle of the major axis from
# the horizontal in degrees) every 0.25 A of height, "speed" (t [s], settling speed −v [cm/s]) every 0.01 s.
XIA2009_SED = {
    "path": (
        (0.50, 1.9937), (0.75, 1.9945), (1.00, 1.9953), (1.25, 1.9974), (1.50, 2.0003), (1.75, 2.0033),
        (2.00, 2.0062), (2.25, 2.0087), (2.50, 2.0078), (2.75, 2.0069), (3.00, 2.0055), (3.25, 2.0028),
        (3.50, 2.0001), (3.75, 1.9974), (4.00, 1.9947), (4.25, 1.9920), (4.50, 1.9894), (4.75, 1.9867),
        (5.00, 1.9860), (5.25, 1.9878), (5.50, 1.9895), (5.75, 1.9903), (6.00, 1.9909), (6.25, 1.9914),
        (6.50, 1.9919), (6.75, 1.9929), (7.00, 1.9951), (7.25, 1.9972), (7.50, 1.9994), (7.75, 1.9950),
        (8.00, 1.9905), (8.25, 1.9860), (8.50, 1.9812), (8.75, 1.9744), (9.00, 1.9676), (9.25, 1.9607),
        (9.50, 1.9539), (9.75, 1.9470), (10.00, 1.9425), (10.25, 1.9395), (10.50, 1.9366), (10.75, 1.9363),
        (11.00, 1.9427), (11.25, 1.9491), (11.50, 1.9556), (11.75, 1.9604), (12.00, 1.9638), (12.25, 1.9672),
        (12.50, 1.9707), (12.75, 1.9741), (13.00, 1.9695), (13.25, 1.9646), (13.50, 1.9539), (13.75, 1.9410),
        (14.00, 1.9281), (14.25, 1.9138), (14.50, 1.8977), (14.75, 1.8815), (15.00, 1.8655), (15.25, 1.8562),
        (15.50, 1.8470), (15.75, 1.8378), (16.00, 1.8329), (16.25, 1.8298), (16.50, 1.8363), (16.75, 1.8460),
        (17.00, 1.8558), (17.25, 1.8655), (17.50, 1.8746), (17.75, 1.8831), (18.00, 1.8898), (18.25, 1.8811),
        (18.50, 1.8724), (18.75, 1.8611), (19.00, 1.8355), (19.25, 1.8092), (19.50, 1.7775), (19.75, 1.7302),
        (20.00, 1.6753), (20.25, 1.6376), (20.50, 1.5959), (20.75, 1.5548), (21.00, 1.5263), (21.25, 1.4997),
        (21.50, 1.4878), (21.75, 1.4934), (22.00, 1.5069), (22.25, 1.5452), (22.50, 1.5918), (22.75, 1.6718),
        (23.00, 1.7219), (23.25, 1.7707), (23.50, 1.8534), (23.75, 1.9330),
    ),
    "angle": (
        (0.50, -1.25), (0.75, -1.40), (1.00, -1.01), (1.25, -0.59), (1.50, -0.18), (1.75, 0.24),
        (2.00, 0.53), (2.25, 0.76), (2.50, 0.98), (2.75, 1.21), (3.00, 1.42), (3.25, 1.25),
        (3.50, 1.07), (3.75, 0.89), (4.00, 0.63), (4.25, 0.29), (4.50, -0.04), (4.75, -0.38),
        (5.00, -0.41), (5.25, -0.38), (5.50, -0.35), (5.75, -0.32), (6.00, -0.29), (6.25, -0.27),
        (6.50, -0.24), (6.75, -0.20), (7.00, 0.13), (7.25, 0.47), (7.50, 0.81), (7.75, 1.14),
        (8.00, 1.48), (8.25, 1.82), (8.50, 2.01), (8.75, 1.55), (9.00, 1.09), (9.25, 0.63),
        (9.50, 0.17), (9.75, -0.29), (10.00, -0.75), (10.25, -1.21), (10.50, -1.65), (10.75, -2.10),
        (11.00, -2.54), (11.25, -2.79), (11.50, -2.27), (11.75, -1.75), (12.00, -1.23), (12.25, -0.36),
        (12.50, 0.62), (12.75, 1.60), (13.00, 2.58), (13.25, 3.51), (13.50, 3.85), (13.75, 4.20),
        (14.00, 4.18), (14.25, 3.44), (14.50, 2.70), (14.75, 1.96), (15.00, 0.62), (15.25, -0.86),
        (15.50, -2.34), (15.75, -3.82), (16.00, -4.58), (16.25, -5.29), (16.50, -5.98), (16.75, -5.41),
        (17.00, -4.84), (17.25, -3.79), (17.50, -2.17), (17.75, -0.55), (18.00, 1.11), (18.25, 3.72),
        (18.50, 6.32), (18.75, 7.48), (19.00, 8.63), (19.25, 9.62), (19.50, 8.89), (19.75, 7.32),
        (20.00, 4.33), (20.25, 0.73), (20.50, -3.35), (20.75, -8.59), (21.00, -11.07), (21.25, -12.80),
        (21.50, -16.30), (21.75, -17.04), (22.00, -15.72), (22.25, -12.85), (22.50, -2.63), (22.75, 7.94),
        (23.00, 22.19), (23.25, 31.19), (23.50, 38.57), (23.75, 41.73),
    ),
    "speed": (
        (0.01, 0.2054), (0.02, 0.5041), (0.03, 0.6893), (0.04, 0.8366), (0.05, 0.9423), (0.06, 1.0413),
        (0.07, 1.1099), (0.08, 1.1504), (0.09, 1.1596), (0.10, 1.1673), (0.11, 1.1687), (0.12, 1.1641),
        (0.13, 1.1585), (0.14, 1.1559), (0.15, 1.1533), (0.16, 1.1604), (0.17, 1.1702), (0.18, 1.1858),
        (0.19, 1.2037), (0.20, 1.2227), (0.21, 1.2387), (0.22, 1.2538), (0.23, 1.2624), (0.24, 1.2703),
        (0.25, 1.2775), (0.26, 1.2789), (0.27, 1.2804), (0.28, 1.2813), (0.29, 1.2813), (0.30, 1.2812),
        (0.31, 1.2812), (0.32, 1.2812), (0.33, 1.2811), (0.34, 1.2811), (0.35, 1.2811), (0.36, 1.2810),
        (0.37, 1.2810), (0.38, 1.2810), (0.39, 1.2817), (0.40, 1.2827), (0.41, 1.2838), (0.42, 1.2848),
        (0.43, 1.2888), (0.44, 1.2929), (0.45, 1.2969), (0.46, 1.2983), (0.47, 1.2997), (0.48, 1.3008),
        (0.49, 1.3008), (0.50, 1.3007), (0.51, 1.3004), (0.52, 1.2998), (0.53, 1.2992), (0.54, 1.2986),
        (0.55, 1.2974), (0.56, 1.2962), (0.57, 1.2951), (0.58, 1.2947), (0.59, 1.2954), (0.60, 1.2961),
        (0.61, 1.2963), (0.62, 1.2963), (0.63, 1.2963), (0.64, 1.2962), (0.65, 1.2960), (0.66, 1.2956),
        (0.67, 1.2951), (0.68, 1.2947), (0.69, 1.2942), (0.70, 1.2938), (0.71, 1.2935), (0.72, 1.2932),
        (0.73, 1.2928), (0.74, 1.2925), (0.75, 1.2922), (0.76, 1.2918), (0.77, 1.2929), (0.78, 1.2942),
        (0.79, 1.2954), (0.80, 1.2967), (0.81, 1.2979), (0.82, 1.2992), (0.83, 1.2987), (0.84, 1.2972),
        (0.85, 1.2957), (0.86, 1.2942), (0.87, 1.2927), (0.88, 1.2915), (0.89, 1.2919), (0.90, 1.2923),
        (0.91, 1.2927), (0.92, 1.2932), (0.93, 1.2938), (0.94, 1.2946), (0.95, 1.2953), (0.96, 1.2961),
        (0.97, 1.2968),
    ),
}
# the events of the same digitised curves: the settling speed is steady from 0.5 s on at 1.2952 cm/s (its
# mean, trapezoidal, over 0.50–0.97 s; the points scatter between 1.2914 and 1.3007), i.e. Re = V A/ν = 12.95;
# the angle overshoots broadside to −17.22° at y = 21.71 A, then swings to +9.7° at 19.2 A and decays (within
# ±1.4° below y = 8 A); the largest sideways excursion is 0.516 A (x = 1.484 A) at y = 21.58 A.
XIA2009_SED_EVENTS = {
    "length_cm": 0.1, "gravity_cm_s2": 981.0, "terminal_speed_cm_s": 1.2952, "angle_overshoot_deg": 17.22,
    "y_at_overshoot_over_a": 21.71, "max_drift_over_a": 0.516, "y_at_max_drift_over_a": 21.58,
}

# the published references a report knows: Table 1 and the FHJ curve here, each benchmark's columns in
# studies/comparisons/
REFERENCES = {"table1": TABLE1, "sdr": "studies/comparisons/shear.py", "sdm": FHJ1994_MIGRATION,
              "ddd": "studies/comparisons/ddd.py", "sed": "studies/comparisons/sed.py",
              "dkt_uhlmann": UHLMANN2005_DKT, "creeping_settling": "studies/comparisons/settling.py",
              "ten_cate": "studies/comparisons/ten_cate.py"}


def table1_row(scheme: str, viscosity_ratio: float) -> Table1Row | None:
    """The Table-1 row of a scheme and viscosity ratio, or None when the paper has none."""
    for row in TABLE1:
        if row.scheme == str(scheme) and abs(row.viscosity_ratio - float(viscosity_ratio)) < 1e-9 * row.viscosity_ratio:
            return row
    return None


__all__ = ["TABLE1", "Table1Row", "table1_row", "REFERENCES", "FHJ1994_MIGRATION", "UHLMANN2005_DKT",
           "UHLMANN2005_DKT_EVENTS", "KOBLITZ2017_DKT_LEADING", "XIA2009_SED", "XIA2009_SED_EVENTS"]
