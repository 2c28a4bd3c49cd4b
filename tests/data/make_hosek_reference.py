#!/usr/bin/env python3
"""Independent reference values of the Hosek–Wilkie 2012/2013 sky model (version 1.4a).

Evaluates the published formula directly on the shipped coefficient JSON, in double precision,
written from the paper and the data README (not from Velum's Rust code):

  F(θ, γ) = (1 + A·exp(B / (cos θ + 0.01))) · (C + D·exp(E·γ) + F·cos²γ + G·χ(H, γ) + I·√cos θ)
  χ(g, α) = (1 + cos²α) / (1 + g² − 2g·cos α)^{3/2}
  radiance = F · L_M

with the nine coefficients stored A, B, C, D, E, F, G, I, H, each a quintic Bézier in
x = (elevation / (π/2))^{1/3}, interpolated linearly in turbidity and albedo; the spectral fit
interpolated linearly between its 11 bands (320…720 nm, fading to 0 at 760 nm as in the authors'
code), integrated against the CIE 1931 2° matching functions averaged over Velum's 10 nm bins; the
2013 solar disc radiance from the piecewise cubic tables and the fifth-order limb darkening.

Writes tests/data/hosek_reference.csv. Run from the repository root:
    python3 tests/data/make_hosek_reference.py
"""

import csv
import json
import math
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = json.load(open(os.path.join(ROOT, "src/sky/data/hosek_wilkie_1.4a.json")))["arrays"]
BANDS = [320 + 40 * k for k in range(11)]

XYZ_TO_REC709 = [
    [3.24096994, -1.53738318, -0.49861076],
    [-0.96924364, 1.87596750, 0.04155506],
    [0.05563008, -0.20397696, 1.05697151],
]


def bezier(values, x):
    return sum(math.comb(5, k) * (1 - x) ** (5 - k) * x**k * values[k] for k in range(6))


def cooked(dataset, stride, turbidity, albedo, elevation_rad, n):
    """Coefficients (n per control point) at (turbidity, albedo, elevation)."""
    x = (elevation_rad / (math.pi / 2)) ** (1 / 3)
    t_low = int(math.floor(turbidity))
    frac = turbidity - t_low
    out = [0.0] * n
    for a_index, a_weight in ((0, 1 - albedo), (1, albedo)):
        for t, t_weight in ((t_low, 1 - frac), (t_low + 1, frac)):
            if t_weight == 0 or t > 10:
                continue
            base = a_index * stride * 10 + (t - 1) * stride
            for i in range(n):
                ctrl = [dataset[base + k * n + i] for k in range(6)]
                out[i] += a_weight * t_weight * bezier(ctrl, x)
    return out


def perez(c, cos_theta, gamma):
    cos_theta = max(cos_theta, 0.0)
    cg = math.cos(gamma)
    A, B, C, D, E, F, G, I, H = c  # storage order A B C D E F G I H
    mie = (1 + cg * cg) / (1 + H * H - 2 * H * cg) ** 1.5
    return (1 + A * math.exp(B / (cos_theta + 0.01))) * (
        C + D * math.exp(E * gamma) + F * cg * cg + G * mie + I * math.sqrt(cos_theta)
    )


def channel(name_sky, name_rad, t, alb, elev, cos_theta, gamma):
    c = cooked(DATA[name_sky], 54, t, alb, elev, 9)
    lm = cooked(DATA[name_rad], 6, t, alb, elev, 1)[0]
    return perez(c, cos_theta, gamma) * lm


def direction(el_deg, az_deg):
    h, a = math.radians(el_deg), math.radians(az_deg)
    return (math.cos(h) * math.sin(a), math.sin(h), -math.cos(h) * math.cos(a))


def cmf_bins():
    rows = []
    with open(os.path.join(ROOT, "src/sky/data/cie1931_2deg_cmf.csv")) as f:
        next(f)
        for line in f:
            if line.strip():
                rows.append([float(v) for v in line.split(",")])

    def interp(nm, col):
        for k in range(1, len(rows)):
            if rows[k][0] > nm:
                a, b = rows[k - 1], rows[k]
                t = (nm - a[0]) / (b[0] - a[0])
                return a[col] * (1 - t) + b[col] * t
        return rows[-1][col]

    bins = []
    for i in range(48):
        lo = 360 + 10 * i
        bins.append([sum(interp(lo + s + 0.5, c) for s in range(10)) / 10 for c in (1, 2, 3)])
    return bins


CMF = cmf_bins()


def band_interp(values, nm):
    """The authors' wavelength interpolation between band centres."""
    low = int(math.floor((nm - 320) / 40))
    if low < 0 or low >= 11:
        return 0.0
    f = (nm - 320) / 40 - low
    r = (1 - f) * values[low]
    if low + 1 < 11:
        r += f * values[low + 1]
    return r


def to_rgb(spectrum):
    xyz = [683 * 10 * sum(spectrum[i] * CMF[i][c] for i in range(48)) for c in range(3)]
    return [sum(XYZ_TO_REC709[r][c] * xyz[c] for c in range(3)) for r in range(3)], xyz[1]


def sky_spectral_rgb(t, alb, elev, cos_theta, gamma):
    bands = [channel(f"dataset{b}", f"datasetRad{b}", t, alb, elev, cos_theta, gamma) for b in BANDS]
    spectrum = [band_interp(bands, 365 + 10 * i) for i in range(48)]
    return to_rgb(spectrum)


def solar_centre(t, elev, nm):
    t_low = int(t) - 1
    t_frac = t - (t_low + 1)
    if t_low == 9:
        t_low, t_frac = 8, 1.0
    wl_low = int((nm - 320) / 40)
    wl_frac = (nm - 320) / 40 - wl_low
    if wl_low == 10:
        wl_low, wl_frac = 9, 1.0

    def piece(ti, wi):
        data = DATA[f"solarDataset{BANDS[wi]}"]
        pos = min(int((2 * elev / math.pi) ** (1 / 3) * 45), 44)
        start = (pos / 45) ** 3 * math.pi / 2
        c = data[180 * ti + 4 * pos : 180 * ti + 4 * pos + 4]  # highest power first
        x = elev - start
        return ((c[0] * x + c[1]) * x + c[2]) * x + c[3]

    centre = (1 - t_frac) * ((1 - wl_frac) * piece(t_low, wl_low) + wl_frac * piece(t_low, wl_low + 1)) + t_frac * (
        (1 - wl_frac) * piece(t_low + 1, wl_low) + wl_frac * piece(t_low + 1, wl_low + 1)
    )
    ld = [
        (1 - wl_frac) * DATA[f"limbDarkeningDataset{BANDS[wl_low]}"][i]
        + wl_frac * DATA[f"limbDarkeningDataset{BANDS[wl_low + 1]}"][i]
        for i in range(6)
    ]
    # Disc mean of the limb darkening: ∫0^1 P(μ) 2μ dμ = Σ 2 c_i / (i + 2), by Simpson instead.
    n = 2000
    acc = 0.0
    for k in range(n + 1):
        mu = k / n
        w = 1 if k in (0, n) else (4 if k % 2 else 2)
        acc += w * sum(ld[i] * mu**i for i in range(6)) * 2 * mu
    mean_ld = acc / (3 * n)
    return max(centre, 0.0), mean_ld


def sun_rgb(t, elev):
    centre = [0.0] * 48
    mean = [0.0] * 48
    for i in range(48):
        nm = 365 + 10 * i
        if nm <= 720:
            c, m = solar_centre(t, elev, nm)
            centre[i] = c
            mean[i] = c * m
    rgb, _ = to_rgb(mean)
    _, y_centre = to_rgb(centre)
    return rgb, y_centre


CASES = [
    # sun_el, sun_az, turbidity, albedo, view_el, view_az
    (45.0, 180.0, 3.0, 0.2, 90.0, 0.0),
    (45.0, 180.0, 3.0, 0.2, 20.0, 120.0),
    (45.0, 180.0, 3.0, 0.2, 2.0, 0.0),
    (10.0, 90.0, 2.0, 0.0, 10.0, 110.0),
    (10.0, 90.0, 2.0, 0.0, 30.0, 270.0),
    (76.5, 180.0, 3.0, 0.3, 60.0, 30.0),
    (30.0, 250.0, 6.7, 1.0, 5.0, 200.0),
    (0.0, 100.0, 10.0, 0.5, 0.0, 100.0 + 40.0),
    (90.0, 0.0, 1.0, 0.1, 15.0, 45.0),
    (60.0, 135.0, 9.5, 0.7, 45.0, 315.0),
]


def main():
    out = os.path.join(ROOT, "tests/data/hosek_reference.csv")
    with open(out, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(
            ["kind", "sun_el_deg", "sun_az_deg", "turbidity", "albedo", "view_el_deg", "view_az_deg", "R", "G", "B", "Y_centre"]
        )
        for sun_el, sun_az, t, alb, v_el, v_az in CASES:
            s = direction(sun_el, sun_az)
            v = direction(v_el, v_az)
            gamma = math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(s, v)))))
            cos_theta = v[1]
            elev = math.radians(sun_el)
            rgb = [
                683 * channel(f"datasetRGB{c}", f"datasetRGBRad{c}", t, alb, elev, cos_theta, gamma) for c in (1, 2, 3)
            ]
            w.writerow(["rgb", sun_el, sun_az, t, alb, v_el, v_az] + [f"{x:.9e}" for x in rgb] + [""])
            spec, _ = sky_spectral_rgb(t, alb, elev, cos_theta, gamma)
            w.writerow(["spectral", sun_el, sun_az, t, alb, v_el, v_az] + [f"{x:.9e}" for x in spec] + [""])
        for sun_el, t in [(76.5, 3.0), (60.0, 2.0), (30.0, 3.0), (5.0, 4.5), (90.0, 1.0), (0.0, 10.0)]:
            rgb, y_centre = sun_rgb(t, math.radians(sun_el))
            w.writerow(["sun", sun_el, 180.0, t, 0.3, "", ""] + [f"{x:.9e}" for x in rgb] + [f"{y_centre:.9e}"])
    print("wrote", out)


if __name__ == "__main__":
    main()
