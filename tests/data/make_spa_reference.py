"""Reference solar positions for Velum's SPA tests, from pvlib's independent NREL SPA port.

Run:  pip install pvlib==0.16.1 && python3 tests/data/make_spa_reference.py > tests/data/spa_reference_pvlib.csv

pvlib.spa is a NumPy transcription of Reda & Andreas (NREL/TP-560-34302) written separately from
the Rust `solar-positioning` crate Velum uses. It takes Unix seconds as floats, so it works for
any year (pandas timestamps would overflow outside 1677-2262); its calendar is proleptic
Gregorian with astronomical year numbering, like chrono's. The rows cover years -2000..6000,
both poles, the antimeridian, the zenith and the horizon, with random pressures (0 = no
refraction), temperatures and delta T. The columns are `velum sun --batch` input columns plus
pvlib's outputs (prefixed `pvlib_`), which Velum carries through untouched.
"""
import calendar
import csv
import math
import random
import sys

import numpy as np
from pvlib import spa

random.seed(20261212)


def days_from_civil(y, m, d):
    """Days since 1970-01-01 in the proleptic Gregorian calendar (H. Hinnant's algorithm)."""
    y -= m <= 2
    era = y // 400  # floor division (the C original adjusts for truncation)
    yoe = y - era * 400
    doy = (153 * (m + (-3 if m > 2 else 9)) + 2) // 5 + d - 1
    doe = yoe * 365 + yoe // 4 - yoe // 100 + doy
    return era * 146097 + doe - 719468
rows = []


def add(year, month, day, hour, minute, second, lat, lon, elev, pressure, temp, delta_t):
    rows.append((year, month, day, hour, minute, second, lat, lon, elev, pressure, temp, delta_t))


for _ in range(300):
    year = random.randint(-1999, 5999)
    month = random.randint(1, 12)
    day = random.randint(1, 28)
    add(year, month, day, random.randint(0, 23), random.randint(0, 59), random.randint(0, 59),
        random.uniform(-90, 90), random.uniform(-180, 180), random.uniform(0, 5000),
        random.choice([0.0, random.uniform(500, 1050)]), random.uniform(-40, 45),
        random.uniform(0, 40000))
# Modern era, realistic delta T.
for _ in range(100):
    add(random.randint(1900, 2100), random.randint(1, 12), random.randint(1, 28),
        random.randint(0, 23), random.randint(0, 59), random.randint(0, 59),
        random.uniform(-90, 90), random.uniform(-180, 180), random.uniform(0, 3000),
        random.uniform(700, 1050), random.uniform(-30, 40), random.uniform(60, 75))
# Extremes: the ends of the range, the poles, the antimeridian, leap days, year boundaries.
for lat in (90.0, -90.0, 89.9999, -89.9999, 0.0):
    for lon in (180.0, -180.0, 0.0, 179.9999):
        add(2025, 6, 21, 12, 0, 0, lat, lon, 0.0, 1013.25, 10.0, 69.0)
        add(2025, 12, 21, 0, 0, 0, lat, lon, 0.0, 1013.25, 10.0, 69.0)
add(-2000, 1, 1, 0, 0, 0, 36.9387, 31.1722, 40.0, 1010.0, 10.0, 40000.0)
add(6000, 12, 31, 12, 0, 0, 36.9387, 31.1722, 40.0, 1010.0, 10.0, 30000.0)
add(0, 6, 21, 12, 0, 0, 36.9387, 31.1722, 40.0, 1010.0, 10.0, 10580.0)
add(2024, 2, 29, 23, 59, 59, 46.2044, 6.1432, 375.0, 970.0, 10.0, 69.2)
add(1999, 12, 31, 23, 59, 59, -0.1807, -78.4678, 2850.0, 720.0, 14.0, 63.8)
add(2000, 1, 1, 0, 0, 0, -0.1807, -78.4678, 2850.0, 720.0, 14.0, 63.8)
add(1900, 2, 28, 12, 0, 0, 51.4779, -0.0015, 46.0, 1013.25, 10.0, -2.7)

writer = csv.writer(sys.stdout, lineterminator="\n")
writer.writerow(["utc_iso", "latitude_deg", "longitude_deg", "elevation_m", "pressure_hpa",
                 "temperature_c", "delta_t_s", "pvlib_zenith_deg", "pvlib_apparent_zenith_deg",
                 "pvlib_azimuth_deg", "pvlib_apparent_elevation_deg", "pvlib_equation_of_time_min"])
for (year, month, day, hour, minute, second, lat, lon, elev, pressure, temp, delta_t) in rows:
    unix = days_from_civil(year, month, day) * 86400 + hour * 3600 + minute * 60 + second
    if 1970 <= year <= 9999:
        assert unix == calendar.timegm((year, month, day, hour, minute, second, 0, 0, 0))
    app_zen, zen, app_elev, elev_deg, azim, eot = spa.solar_position_numpy(
        np.array([float(unix)]), lat, lon, elev, pressure, temp, delta_t, 0.5667, 1,
        sst=False, esd=False)
    year_text = f"-{-year:04d}" if year < 0 else f"{year:04d}"
    stamp = f"{year_text}-{month:02d}-{day:02d}T{hour:02d}:{minute:02d}:{second:02d}Z"
    writer.writerow([stamp, repr(lat), repr(lon), repr(elev), repr(pressure), repr(temp),
                     repr(delta_t), repr(float(zen[0])), repr(float(app_zen[0])),
                     repr(float(azim[0])), repr(float(app_elev[0])), repr(float(eot[0]))])
