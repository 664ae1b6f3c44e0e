"""What the validation scorers beside this file share: reading the front end's fixes and the
simulator's truth.csv, matching them by (ping, transponder), the system configuration's
reply frequencies, and the number formats of their summaries.

The scorers are run as scripts (python3 tools/validation/NAME.py), so Python finds this
module in the script's own folder without any installation.
"""
import csv
import math

import yaml


def read_csv(path):
    """Rows of a CSV file as dicts. A transponder id keeps no leading apostrophe: the fixes
    writer puts one before an id that a spreadsheet would read as a formula."""
    with open(path, newline="", encoding="utf-8-sig") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        t = r.get("transponder", "")
        if t.startswith("'"):
            r["transponder"] = t[1:]
    return rows


def by_reply(rows, ping=str):
    """Rows keyed by (ping, transponder), the key a fix and its truth share; `ping` converts
    the ping column (str keeps it as written)."""
    return {(ping(r["ping"]), r["transponder"]): r for r in rows}


def number(text):
    """A float, or NaN for an empty or missing field."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def optional_number(row, key):
    """row[key] as a float, or None when the field is empty or missing."""
    v = row.get(key, "")
    return float(v) if v not in ("", None) else None


def median(values):
    """Median of the values that are not NaN; NaN when there are none."""
    v = sorted(x for x in values if not math.isnan(x))
    if not v:
        return math.nan
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def fmt(x, digits=6):
    """A summary cell: floats to `digits` significant digits, NaN as an empty cell."""
    if isinstance(x, float):
        if math.isnan(x):
            return ""
        return f"{x:.{digits}g}"
    return str(x)


def load_config(path):
    """The system configuration (docs/formats.md) as plain YAML."""
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f)


def reply_centre_hz(reply, tool):
    """Centre frequency of a reply block: a sweep's mid-band, a tone's or a code's carrier.
    Other replies (a recorded waveform) stop `tool` with a message."""
    kind = reply.get("type")
    if kind in ("lfm", "hfm"):
        return 0.5 * (float(reply["f_start_hz"]) + float(reply["f_end_hz"]))
    if kind in ("cw", "bpsk"):
        return float(reply["f_hz"])
    raise SystemExit(f"{tool}: reply type {kind!r} has no centre frequency here")


def centre_frequencies_hz(config, tool):
    """{transponder id: reply centre frequency (Hz)} of a configuration."""
    return {t["id"]: reply_centre_hz(t["reply"], tool) for t in config["transponders"]}
