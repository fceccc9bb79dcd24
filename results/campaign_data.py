"""Reading a campaign's output folder (`bisac run`): the CSV rows, meta.json,
and the scheme name of a row (semi_dynamic + fixed -> semi_dynamic_f1)."""

import csv
import json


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
