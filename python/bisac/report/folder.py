"""A campaign folder as `bisac report` reads it: summary.csv and meta.json, as
`bisac run` (or `bisac merge`) writes them, checked before anything is drawn.

    f = Folder.load("results/smoke")      # raises ReportError for a bad folder
    f.keys, f.values["snr_threshold_db"]   # the sweep keys and each key's values (text)
    f.row("maneuverable", f.points[0])     # the point's `all` row (slots 2..N): {column: text}
    f.num(row, "rmse_pos_m")               # a column as float (nan stays nan)

Every value is kept as summary.csv's text, so a table can print it at its
stated rounding and a test can compare it with the file.
"""

import csv
import glob
import json
import math
import os

# meta.json's format_version this report reads (montecarlo/summary_writer.h,
# kCampaignFormatVersion). A meta.json without the key predates it and has the
# same layout (its columns are checked all the same).
FORMAT_VERSION = 1

# summary.csv's columns the report reads, after scheme, fixed and the sweep keys.
NEEDED = ("slot", "trials", "rmse_pos_m", "rmse_pos_lo_m", "rmse_pos_hi_m",
          "pcrb_known_start_pos_m2", "crb_pred_m2", "crb_true_m2", "nees_mean", "nees_se",
          "nees_lo", "nees_hi", "snr_mean_db", "snr_p05_db", "outage", "outage_se", "coverage",
          "coverage_se", "sca_iters_mean", "infeasible_slots", "diverged_trials", "psi_used")
NUMERIC = tuple(c for c in NEEDED if c != "slot")


class ReportError(Exception):
    """A folder the report cannot read: the message names the file, what is
    wrong and what is expected (`bisac report` exits 2 with it)."""


def scheme_of(row):
    """The scheme label of a row (older folders: semi_dynamic + fixed f1)."""
    if row["scheme"] == "semi_dynamic" and row.get("fixed") in ("f1", "f2"):
        return "semi_dynamic_" + row["fixed"]
    return row["scheme"]


def to_float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def _other_format(path):
    """What a folder without summary.csv holds, if it is another bisac output."""
    def has(pattern):
        return sorted(glob.glob(os.path.join(path, pattern)))
    if has("*.bisacshard"):
        return ("it holds shard files of `bisac run --shard I/N`; merge them first "
                f"(bisac merge {path} --out MERGED), then report on MERGED")
    if has("*.bisackpt"):
        return ("it holds only the checkpoint of an interrupted run; finish it "
                "(bisac run CAMPAIGN.toml --out DIR --resume), then report")
    if has("convergence.csv"):
        return "it holds `bisac convergence` output, not a campaign"
    return "a campaign folder is what `bisac run CAMPAIGN.toml --out DIR` writes"


def _read_meta(path):
    meta_path = os.path.join(path, "meta.json")
    if not os.path.isfile(meta_path):
        raise ReportError(f"{meta_path}: missing (`bisac run` writes it last, so its folder is "
                          "incomplete or not a campaign's)")
    try:
        with open(meta_path, encoding="utf-8") as f:
            meta = json.load(f)
    except (ValueError, UnicodeDecodeError) as e:
        raise ReportError(f"{meta_path}: not JSON ({e})") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("campaign"), dict) \
            or not isinstance(meta.get("points"), list):
        raise ReportError(f"{meta_path}: not the meta.json of `bisac run` (needs the keys "
                          "'campaign' and 'points'; e.g. `bisac calibrate-psi --json` writes "
                          "another format)")
    version = meta.get("format_version")
    if version is not None and (isinstance(version, bool) or version != FORMAT_VERSION):
        raise ReportError(f"{meta_path}: format_version = {json.dumps(version)}: this report "
                          f"reads format_version {FORMAT_VERSION} (a folder of another bisac "
                          "format: report it with the bisac that wrote it)")
    return meta


def _read_summary(path):
    """(header, rows as lists of text) of PATH/summary.csv, its header checked."""
    csv_path = os.path.join(path, "summary.csv")
    with open(csv_path, newline="", encoding="utf-8") as f:
        lines = list(csv.reader(f))
    if not lines or not lines[0]:
        raise ReportError(f"{csv_path}: empty (no header line)")
    header = lines[0]
    if header[0] == "slot" or (header[:2] == ["scheme", "fixed"] and "t_s" in header):
        raise ReportError(f"{csv_path}: an episode trace (`bisac episode --trace`, "
                          "trajectories.csv), not a campaign summary")
    if header[:2] != ["scheme", "fixed"]:
        raise ReportError(f"{csv_path}: starts with columns {','.join(header[:2])}: a campaign "
                          "summary starts with scheme,fixed (a file of another format)")
    missing = [c for c in NEEDED if c not in header]
    if missing:
        raise ReportError(f"{csv_path}: missing column(s) {', '.join(missing)} (the report needs "
                          f"{', '.join(NEEDED)}; a summary of another bisac format?)")
    return header, lines[1:]


def _check_rows(csv_path, header, body):
    """The rows as {column: text}; every numeric column parses."""
    rows = []
    for n, cells in enumerate(body, start=2):
        if len(cells) != len(header):
            raise ReportError(f"{csv_path}:{n}: {len(cells)} values, the header has "
                              f"{len(header)} columns (a truncated or edited file?)")
        row = dict(zip(header, cells))
        for c in NUMERIC:
            if math.isnan(to_float(row[c])) and row[c] != "nan":
                raise ReportError(f"{csv_path}:{n}: {c} = '{row[c]}': must be a number or nan")
        if row["slot"] != "all" and not row["slot"].isdigit():
            raise ReportError(f"{csv_path}:{n}: slot = '{row['slot']}': must be 1, 2, ... or all")
        rows.append(row)
    if not rows:
        raise ReportError(f"{csv_path}: no rows after the header")
    return rows


def _ordered(items):
    out = []
    for x in items:
        if x not in out:
            out.append(x)
    return out


class Folder:
    """A checked campaign folder (Folder.load)."""

    def __init__(self, path, meta, header, rows):
        self.path, self.meta, self.rows = path, meta, rows
        self.keys = header[2:header.index("slot")]
        self.points = _ordered(tuple(r[k] for k in self.keys) for r in rows)
        # Each key's values in the campaign's order: the runner's points run the
        # last key fastest, in file order, so order of appearance is file order.
        self.values = {k: _ordered(p[i] for p in self.points) for i, k in enumerate(self.keys)}
        listed = meta["campaign"].get("schemes") or []
        seen = _ordered(scheme_of(r) for r in rows)
        self.schemes = [s for s in listed if s in seen] + [s for s in seen if s not in listed]
        self._index = {(scheme_of(r), tuple(r[k] for k in self.keys), r["slot"]): r for r in rows}
        self.slots = sorted({int(r["slot"]) for r in rows if r["slot"] != "all"})
        scenario = meta["campaign"].get("scenario") or {}
        self.num_slots = int(scenario.get("num_slots") or (self.slots[-1] if self.slots else 0))
        self.format_version = meta.get("format_version")

    @classmethod
    def load(cls, path):
        """Reads and checks PATH/summary.csv and PATH/meta.json; ReportError if bad."""
        path = os.fspath(path)
        if not os.path.exists(path):
            raise ReportError(f"{path}: no such folder")
        if not os.path.isdir(path):
            raise ReportError(f"{path}: a file, not a folder (give the campaign folder that "
                              "holds summary.csv and meta.json)")
        if not os.path.isfile(os.path.join(path, "summary.csv")):
            raise ReportError(f"{path}: no summary.csv: {_other_format(path)}")
        meta = _read_meta(path)
        header, body = _read_summary(path)
        rows = _check_rows(os.path.join(path, "summary.csv"), header, body)
        folder = cls(path, meta, header, rows)
        folder._check_against_meta()
        return folder

    def _check_against_meta(self):
        csv_path = os.path.join(self.path, "summary.csv")
        swept = [a.get("key") for a in self.meta["campaign"].get("sweep") or []]
        if swept != self.keys:
            raise ReportError(f"{csv_path}: sweep columns ({', '.join(self.keys) or 'none'}) are "
                              f"not meta.json's campaign.sweep ({', '.join(swept) or 'none'}): "
                              "files of two different runs?")
        for s in self.schemes:
            for p in self.points:
                if self.row(s, p) is None:
                    raise ReportError(f"{csv_path}: no `all` row of {s} at "
                                      f"{self.point_label(p) or 'the base point'}")

    def row(self, scheme, point, slot="all"):
        """The row of (scheme, point, slot) as {column: text}, or None."""
        return self._index.get((scheme, tuple(point), str(slot)))

    def slot_rows(self, scheme, point):
        """The per-slot rows of (scheme, point), by slot."""
        rows = (self.row(scheme, point, n) for n in self.slots)
        return [r for r in rows if r is not None]

    @staticmethod
    def num(row, column):
        return to_float(row[column])

    def point_label(self, point):
        """'key = value, key = value' ('' without a sweep)."""
        return ", ".join(f"{k} = {v}" for k, v in zip(self.keys, point))

    def point_meta(self, point):
        """meta.json's points[k] of `point` ({} when it has none)."""
        want = dict(zip(self.keys, point))
        for p in self.meta.get("points", []):
            values = {k: str(v) for k, v in (p.get("values") or {}).items()}
            if values == want:
                return p
        return {}

    def calibrated(self):
        """True when psi was calibrated (at every point or once)."""
        return self.meta.get("psi_source") == "calibrated"

    def run_meta(self):
        """{commit, seed, trials, campaign} for figstyle.save's PDF metadata."""
        campaign = self.meta["campaign"]
        return {"commit": self.meta.get("git_commit", "unknown"),
                "seed": self.meta.get("seed", campaign.get("seed")),
                "trials": self.meta.get("trials", campaign.get("trials")),
                "campaign": campaign.get("name", os.path.basename(os.path.normpath(self.path)))}
