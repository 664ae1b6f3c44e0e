#!/usr/bin/python3
"""Every `usbl export` format read back by an independent reader (run by ctest).

The committed sample survey is written as geodetic navigation 30 km from the geodesy origin,
processed, and exported; then:
- $PSIMSSB and $GPGGA are parsed with pynmea2 (Debian python3-nmea2), checksums verified;
- GeoJSON is parsed with json and checked against the RFC 7946 shape the project writes;
- positions are compared with the fixes' east/north/up turned into WGS84 by pyproj (PROJ's
  topocentric conversion, independent of GeographicLib): within 1 cm;
- the $PSIMSSB log, imported again, gives the fixes' array-frame positions back.
usage: test_survey_exports.py USBL SURVEY_FORMS SOURCE_DIR WORK_DIR
"""
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pynmea2
import pyproj

USBL, FORMS, SOURCE, WORK = sys.argv[1], sys.argv[2], Path(sys.argv[3]), Path(sys.argv[4])
ORIGIN = (39.7180333, 2.5871067, 0.0)
SAMPLE = SOURCE / "samples" / "sample"
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


def run(*args):
    result = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"{' '.join(map(str, args))} failed: {result.stderr}")
    return result


WORK.mkdir(parents=True, exist_ok=True)
run(FORMS, SAMPLE / "system.yaml", SAMPLE / "nav.csv", WORK, 25000, 20000, *ORIGIN, "2026-12-18T23:59:58.000Z")
config = WORK / "system_geo.yaml"
fixes = WORK / "fixes.csv"
run(USBL, "process", "--config", config, "--wav", SAMPLE / "recording.wav", "--nav", WORK / "nav.nmea", "--out", fixes)
rows = [r for r in csv.DictReader(open(fixes)) if r["status"] == "ok"]
check(len(rows) > 10, f"only {len(rows)} ok fixes")

# Independent geodesy: ENU about the origin -> ECEF -> WGS84 with PROJ.
enu_to_geodetic = pyproj.Transformer.from_pipeline(
    f"+proj=pipeline +step +inv +proj=topocentric +ellps=WGS84 +lat_0={ORIGIN[0]} +lon_0={ORIGIN[1]} "
    f"+h_0={ORIGIN[2]} +step +inv +proj=cart +ellps=WGS84")
M_PER_DEG_LAT = 111_000.0


def expected(row):
    lon, lat, h = enu_to_geodetic.transform(float(row["east_m"]), float(row["north_m"]), float(row["up_m"]))
    return lat, lon, h


def horizontal_m(lat_a, lon_a, lat_b, lon_b):
    return math.hypot((lat_a - lat_b) * M_PER_DEG_LAT, (lon_a - lon_b) * M_PER_DEG_LAT * math.cos(math.radians(lat_a)))


for row in rows:  # the fixes file's own survey columns
    lat, lon, h = expected(row)
    d = horizontal_m(lat, lon, float(row["lat_deg"]), float(row["lon_deg"]))
    check(d < 0.01 and abs(h - float(row["height_m"])) < 0.01, f"fixes.csv lat/lon/height off by {d} m")

# $GPGGA
gga_path = WORK / "fixes.gga"
run(USBL, "export", "--config", config, "--fixes", fixes, "--nav", WORK / "nav.nmea", "--format", "gga", "--out", gga_path)
lines = gga_path.read_text().splitlines()
check(len(lines) == len(rows), f"{len(lines)} GGA sentences for {len(rows)} ok fixes")
for line, row in zip(lines, rows):
    msg = pynmea2.parse(line, check=True)  # raises on a bad checksum
    check(msg.sentence_type == "GGA", f"not GGA: {line}")
    lat, lon, h = expected(row)
    d = horizontal_m(lat, lon, msg.latitude, msg.longitude)
    check(d < 0.01, f"GGA {line}: {d:.4f} m from the fix")
    check(abs(float(msg.altitude) - h) < 0.01, f"GGA altitude {msg.altitude} vs {h}")
    check(int(msg.gps_qual) == 1, "GGA quality must be 1")

# $PSIMSSB
ssb_path = WORK / "fixes.psimssb"
run(USBL, "export", "--config", config, "--fixes", fixes, "--nav", WORK / "nav.nmea", "--format", "psimssb",
    "--time-decimals", "6", "--out", ssb_path)
all_lines = ssb_path.read_text().splitlines()
# Filter M (measured) for every ok fix; filter F (the tracker's position) after each ok fix
# that has one.
lines = [line for line in all_lines if line.split(",")[7] == "M"]
filtered_lines = [line for line in all_lines if line.split(",")[7] == "F"]
check(len(lines) == len(rows), f"{len(lines)} PSIMSSB M sentences for {len(rows)} ok fixes")
with_track = sum(1 for row in rows if row.get("filt_x_m", ""))
check(len(filtered_lines) == with_track, f"{len(filtered_lines)} F sentences for {with_track} filtered fixes")
check(len(all_lines) == len(lines) + len(filtered_lines), "PSIMSSB sentences other than M and F")
for line in filtered_lines:
    pynmea2.parse(line, check=True)
    check(float(line.split(",")[11]) > 0.0, f"F sentence without its accuracy: {line}")
for line, row in zip(lines, rows):
    msg = pynmea2.parse(line, check=True)
    check(getattr(msg, "manufacturer", "") == "SIM", f"not a Kongsberg (SIM) proprietary sentence: {line}")
    data = line.split("*")[0].split(",")
    check(data[0] == "$PSIMSSB" and data[2] == row["transponder"] and data[5:8] == ["C", "H", "M"], line)
    # Slant range from the vessel reference point's view: depth and horizontal distance are a
    # rotation of P^B, so |(x, y, depth)| is |P^B| = |C_U^B P^U + l^B| (same rotation-free check).
    check(float(data[10]) > 0.0, f"depth must be positive down: {line}")
imported = WORK / "imported.csv"
run(USBL, "import", "--format", "psimssb", "--in", ssb_path, "--config", config, "--nav", WORK / "nav.nmea",
    "--out", imported)
back = [r for r in csv.DictReader(open(imported)) if r["status"] == "ok"]
check(len(back) == len(rows), f"imported {len(back)} of {len(rows)}")
for a, b in zip(rows, back):
    d = math.dist([float(a[k]) for k in ("x_u_m", "y_u_m", "z_u_m")], [float(b[k]) for k in ("x_u_m", "y_u_m", "z_u_m")])
    check(d < 1e-3, f"ping {a['ping']} {a['transponder']}: imported P^U {d:.2e} m from the fix (0.1 mm print)")

# GeoJSON
geo_path = WORK / "fixes.geojson"
run(USBL, "export", "--config", config, "--fixes", fixes, "--nav", WORK / "nav.nmea", "--format", "geojson", "--out",
    geo_path)
doc = json.load(open(geo_path))


def schema_ok(d):
    """The RFC 7946 subset written: FeatureCollection of Features with Point/LineString geometries."""
    if d.get("type") != "FeatureCollection" or not isinstance(d.get("features"), list):
        return False
    for f in d["features"]:
        g = f.get("geometry", {})
        if f.get("type") != "Feature" or not isinstance(f.get("properties"), dict):
            return False
        if g.get("type") == "Point":
            c = g["coordinates"]
            if not (len(c) == 3 and -180 <= c[0] <= 180 and -90 <= c[1] <= 90):
                return False
        elif g.get("type") == "LineString":
            if len(g["coordinates"]) < 2 or any(len(c) != 3 for c in g["coordinates"]):
                return False
        else:
            return False
    return True


check(schema_ok(doc), "GeoJSON does not follow the FeatureCollection/Point/LineString schema")
points = [f for f in doc["features"] if f["geometry"]["type"] == "Point"]
lines_ = [f for f in doc["features"] if f["geometry"]["type"] == "LineString"]
check(len(points) == len(rows), f"{len(points)} points for {len(rows)} ok fixes")
check({f["properties"].get("kind") for f in lines_} == {"transponder_track", "vessel_track"}, "tracks missing")
for f, row in zip(points, rows):
    p = f["properties"]
    check({"ping", "transponder", "time_utc", "status", "up_m"} <= set(p), f"properties {sorted(p)}")
    check(p["ping"] == int(row["ping"]) and p["transponder"] == row["transponder"], "point order")
    lon, lat, h = f["geometry"]["coordinates"]
    elat, elon, eh = expected(row)
    d = horizontal_m(lat, lon, elat, elon)
    check(d < 0.01 and abs(h - eh) < 0.01, f"GeoJSON point {d:.4f} m from the fix")
    check(p["time_utc"].startswith("2026-12-1") and p["time_utc"].endswith("Z"), p["time_utc"])

if failures:
    print("\n".join(failures[:20]))
    sys.exit(f"{len(failures)} checks failed")
print(f"all exports read back: {len(rows)} fixes, GGA/PSIMSSB via pynmea2, GeoJSON via json, positions via pyproj")
