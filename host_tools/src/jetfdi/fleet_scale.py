"""A fleet judged at scale (issue 29, item 5): the fleet is cut into
partitions of whole engines (a Parquet or CSV file each, or engines [a, b)
of a simulated fleet, flown by libengine inside the task), each partition is
judged apart on a Dask worker (``jetfdi.parallel``: a local cluster by
default, ``--scheduler tcp://...`` for a distributed one), and only each
engine's small record (``fleet_evaluation.records``) comes back, so a
worker's memory is that of one partition whatever the fleet's size."""

from __future__ import annotations

import csv
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from jetfdi import bundle
from jetfdi.fleet_evaluation import judge, records, summarise
from jetfdi.parallel import run_all

TEXT_COLUMNS = ("phase", "fault", "fault_kind")  # every other column is a number
NEEDED = ("engine", "flight", "phase", "fault", "fault_kind", "severity_pct",
          "sensor_sigmas", "onset_flight")  # fmt: skip


@dataclass(frozen=True)
class Simulated:
    """Engines [first, stop) of a simulated fleet (libengine's engine_fleet_*)."""

    engine: str
    first: int
    stop: int
    flights: int
    seed: int
    noise: bool = True


Source = Simulated | str  # a partition: simulated engines, or a file of whole engines


def read_fleet_file(path: str | os.PathLike[str]) -> dict[str, np.ndarray[Any, Any]]:
    """A fleet partition's rows (``engine_sim fleet``'s columns): a CSV file,
    or a Parquet file (pyarrow). A missing column, a cell that is not a
    number: one line naming the file (and line)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{p}: not a regular file")
    if p.suffix == ".parquet":
        try:
            import pyarrow.parquet as pq
        except ImportError:
            raise ValueError(f"{p}: reading Parquet needs pyarrow (pip install pyarrow)") from None
        t = pq.read_table(p)
        cols = {c: t.column(c).to_numpy() for c in t.column_names}
    else:
        with p.open(newline="", encoding="utf-8") as fh:
            r = csv.reader(fh)
            header = next(r, None)
            if not header:
                raise ValueError(f"{p}: empty (a header row is needed)")
            data: list[list[str]] = [[] for _ in header]
            for line, row in enumerate(r, start=2):
                if len(row) != len(header):
                    raise ValueError(f"{p}:{line}: {len(row)} cells, the header has {len(header)}")
                for j, v in enumerate(row):
                    data[j].append(v)
        cols = {}
        for name, vals in zip(header, data, strict=True):
            if name in TEXT_COLUMNS:
                cols[name] = np.asarray(vals, dtype=str)
                continue
            try:
                cols[name] = np.asarray(vals, dtype=np.float64)
            except ValueError:
                bad = next(i for i, v in enumerate(vals) if not _is_number(v))
                raise ValueError(f"{p}:{bad + 2}: {name} {vals[bad]!r} is not a number") from None
    missing = [c for c in NEEDED if c not in cols]
    if missing:
        raise ValueError(f"{p}: not a fleet file (no {', '.join(missing)}: engine_sim fleet)")
    return cols


def _is_number(v: str) -> bool:
    try:
        float(v)
    except ValueError:
        return False
    return True


def fleet_paths(paths: Sequence[str]) -> list[str]:
    """``--fleet``'s partitions: files as given; a directory, its .parquet
    and .csv files, sorted."""
    out: list[str] = []
    for p in paths:
        d = Path(p)
        if d.is_dir():
            found = sorted(str(f) for f in d.iterdir() if f.suffix in (".parquet", ".csv"))
            if not found:
                raise ValueError(f"--fleet {p}: a directory with no .parquet or .csv file")
            out.extend(found)
        else:
            out.append(p)
    return out


def rows_of(src: Source) -> dict[str, Any]:
    if isinstance(src, Simulated):
        from jetfdi.engine import Engine

        return dict(Engine(src.engine).fleet(src.first, src.stop, src.flights, src.seed, src.noise))
    return read_fleet_file(src)


def judge_source(
    bundle_text: str, src: Source, failed: str | None = None
) -> dict[str, list[dict[str, Any]]]:
    """One partition on a worker: its rows, judged (``failed``: that sensor
    declared failed from the first flight), as each engine's record."""
    b = bundle.loads(bundle_text, "bundle")
    rows = rows_of(src)
    engines = np.unique(np.asarray(rows["engine"]).astype(np.int64))
    flights = int(np.max(rows["flight"])) + 1
    verdicts = judge(b, rows, [int(e) for e in engines], flights, failed)
    return records(b, rows, verdicts, flights)


def evaluate_fleet(
    b: bundle.Bundle,
    sources: Sequence[Source],
    scheduler: str | None = None,
    workers: int | None = None,
    failed: str | None = None,
) -> dict[str, Any]:
    """ProDiMES's figures of the whole fleet, its partitions judged in
    parallel (results in submission order: the same figures whatever the
    workers); ``failed``: a sensor declared failed from the first flight."""
    text = bundle.dumps(b)
    parts = run_all(judge_source, [(text, s, failed) for s in sources], scheduler, workers,
                    "fleet")  # fmt: skip
    per_phase: dict[str, list[dict[str, Any]]] = {}
    for part in parts:
        for phase, recs in part.items():
            per_phase.setdefault(phase, []).extend(recs)
    return summarise(b, per_phase, failed)


def simulated_sources(
    engine: str, engines: int, flights: int, seed: int, per_partition: int | None = None,
    noise: bool = True,
) -> list[Source]:  # fmt: skip
    """A simulated fleet in partitions of ``per_partition`` engines (default:
    an eighth of the fleet, at most 50 engines: enough partitions to keep
    every worker busy to the end, each small enough to hold in memory)."""
    if per_partition is None:
        per_partition = max(1, min(50, engines // 8))
    return [
        Simulated(engine, a, min(a + per_partition, engines), flights, seed, noise)
        for a in range(0, engines, per_partition)
    ]


def write_fleet(
    out_dir: str | os.PathLike[str], engine: str, engines: int, flights: int, seed: int,
    noise: bool = True, per_partition: int | None = None, fmt: str = "parquet",
) -> list[Path]:  # fmt: skip
    """A simulated fleet as partitioned files in ``out_dir`` (new, or an
    empty directory): ``part-00000.parquet`` (or ``.csv``, as engine_sim
    fleet writes it) and on, each the rows of whole engines (the partitions
    of ``simulated_sources``: the same rows ``--fleet-simulate`` judges),
    each written atomically (a temporary beside it, then renamed), with
    progress; what ``evaluate --fleet DIR`` reads."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from jetfdi.engine import Engine

    if fmt not in ("parquet", "csv"):
        raise ValueError(f"--format {fmt}: parquet or csv")
    d = Path(out_dir)
    if d.is_symlink() or (d.exists() and (not d.is_dir() or any(d.iterdir()))):
        raise ValueError(f"--out {d}: must be a new or an empty directory")
    d.mkdir(parents=True, exist_ok=True)
    eng = Engine(engine)
    sources = simulated_sources(engine, engines, flights, seed, per_partition, noise)
    written = []
    for n, src in enumerate(sources):
        assert isinstance(src, Simulated)
        rows = eng.fleet(src.first, src.stop, src.flights, src.seed, src.noise)
        path = d / f"part-{n:05d}.{fmt}"
        tmp = d / f".{path.name}.tmp"
        if fmt == "parquet":
            pq.write_table(pa.table(dict(rows)), tmp)
        else:
            _write_csv(tmp, rows)
        os.replace(tmp, path)
        written.append(path)
        print(f"[fleet] {n + 1}/{len(sources)} partitions written", file=sys.stderr)
    return written


def _write_csv(path: Path, rows: dict[str, Any]) -> None:
    names = list(rows)
    cols = [np.asarray(rows[c]) for c in names]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for i in range(len(cols[0])):
            w.writerow([repr(float(c[i])) if c.dtype.kind == "f" else str(c[i]) for c in cols])
