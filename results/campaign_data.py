"""Reading a campaign's output folder (`bisac run`): the CSV rows, meta.json,
and the scheme name of a row (semi_dynamic + fixed -> semi_dynamic_f1); and
what the table scripts share: writing a file atomically, the paired
difference of per-trial values."""

import csv
import json
import math
import os


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_json(path):
    with open(path) as f:
        return json.load(f)


def scheme_of(row):
    if row["scheme"] == "semi_dynamic":
        return "semi_dynamic_" + row["fixed"]
    return row["scheme"]


def write_atomically(path, text):
    """Writes text to path through a temporary file and a rename (nothing half-written)."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    print("wrote", path)


def paired_difference(a, b):
    """Mean and 95 % half-width of a[t] - b[t] over the trials t both hold
    (dicts trial -> value: a paired difference on common random numbers)."""
    d = [a[t] - b[t] for t in b if t in a]
    if len(d) < 2:
        return float("nan"), float("nan")
    mean = sum(d) / len(d)
    sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (len(d) - 1))
    return mean, 1.96 * sd / math.sqrt(len(d))
