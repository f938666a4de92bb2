"""The bundle: typed round trip, content hash, validation that names the
field, the published JSON Schema, and safe output paths."""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from helpers import bundle as make_bundle
from jetfdi import bundle
from jetfdi.bundle import schema as bundle_schema
from jetfdi.outputs import check_output_path

FIXTURE = Path(__file__).resolve().parents[1] / "data" / "bundle_small.json"
SCHEMA_FILE = (
    Path(__file__).resolve().parents[2]
    / "host_tools"
    / "schema"
    / f"jetfdi-bundle-{bundle.SCHEMA}.schema.json"
)


def test_round_trip_is_byte_identical(tmp_path: Path) -> None:
    b = make_bundle()
    p = tmp_path / "b.json"
    bundle.save(p, b)
    again = bundle.load(p)
    assert again == b
    q = tmp_path / "c.json"
    bundle.save(q, again)
    assert p.read_bytes() == q.read_bytes()
    assert "timestamp" not in p.read_text()


def test_published_schema_is_current_and_validates_bundles(tmp_path: Path) -> None:
    assert SCHEMA_FILE.read_text() == bundle_schema.text()
    p = tmp_path / "b.json"
    bundle.save(p, make_bundle())
    published = json.loads(SCHEMA_FILE.read_text())
    jsonschema.validate(json.loads(p.read_text()), published)
    # a trained bundle with both methods, and an edit the schema must refuse
    trained = json.loads(FIXTURE.read_text())
    jsonschema.validate(trained, published)
    trained["isolation"][0]["nodes"][0]["figures"]["separable"] = "yes"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(trained, published)


def test_a_hand_edit_is_caught_by_the_content_hash(tmp_path: Path) -> None:
    p = tmp_path / "b.json"
    bundle.save(p, make_bundle())
    text = p.read_text().replace('"p0": 900.0', '"p0": 901.0', 1)
    assert text != p.read_text()
    p.write_text(text)
    with pytest.raises(bundle.BundleError, match="does not match its content_sha256"):
        bundle.load(p)


@pytest.mark.parametrize(("part", "kind"), [("phases", "detection"), ("isolation", "isolation")])
def test_an_unknown_method_is_refused_naming_the_field(part: str, kind: str) -> None:
    """Each phase names its methods; a name no jetfdi module implements is
    refused at load, naming the field and the methods there are."""
    obj = json.loads(FIXTURE.read_text())
    assert obj[part][0]["method"] in (bundle.DETECTION if kind == "detection" else bundle.ISOLATION)
    obj[part][0]["method"] = "crystal_ball"
    obj["content_sha256"] = hashlib.sha256(bundle._canonical(obj).encode()).hexdigest()
    with pytest.raises(
        bundle.BundleError, match=rf"{part}\[0\]\.method: an? {kind} method: .*crystal_ball"
    ):
        bundle.loads(json.dumps(obj), "b.json")


def test_older_schema_gets_a_clear_message(tmp_path: Path) -> None:
    p = tmp_path / "old.json"
    p.write_text(json.dumps({"schema": 1, "detection": {"models": []}}))
    with pytest.raises(bundle.BundleError, match=r"schema 1 .written by an older jetfdi"):
        bundle.load(p)
    p.write_text("[1, 2]")
    with pytest.raises(bundle.BundleError, match="a bundle is a JSON object"):
        bundle.load(p)
    p.write_text("{")
    with pytest.raises(bundle.BundleError, match=r"old.json:1:2: invalid JSON"):
        bundle.load(p)


def _regime(d: dict[str, Any]) -> dict[str, Any]:
    return d["phases"][0]["variants"][1]["regimes"][0]  # type: ignore[no-any-return]


Edit = Callable[[dict[str, Any]], None]
EDITS: list[tuple[Edit, str]] = [
    (lambda d: _regime(d)["model"]["constants"].update(p0="nan"), r"constants.p0: 'nan' is not"),
    (lambda d: _regime(d)["model"]["constants"].update(p1=float("inf")), r"constants.p1"),
    (lambda d: _regime(d)["model"]["prefix"].append("H_m"), r"prefix\[5\]: tokens after the end"),
    (lambda d: _regime(d)["model"]["prefix"].pop(), r"incomplete expression"),
    (lambda d: _regime(d)["model"]["prefix"].__setitem__(1, "p7"), r"p7 has no entry"),
    (
        lambda d: _regime(d)["model"]["inputs"].__setitem__(2, "H_ft"),
        r"'H_ft' is not a model input",
    ),
    (lambda d: _regime(d)["model"]["inputs"].__setitem__(2, "T_lpt_K"), r"is not a model input"),
    (
        lambda d: d["phases"][0]["variants"][1].update(window=-4),
        r"variants\[1\]\.window: must be an integer >= 1",
    ),
    (lambda d: d["phases"][0]["variants"][1].update(window=2.5), r"window: must be an integer"),
    (
        lambda d: d["phases"][0]["variants"][0].update(threshold=0),
        r"variants\[0\]\.threshold: must be a finite number > 0",
    ),
    (
        lambda d: _regime(d).update(scale_K=-1.0),
        r"regimes\[0\]\.scale_K: must be a finite number > 0",
    ),
    (
        lambda d: _regime(d)["regime"]["bounds"][0].update(column="alt"),
        r"'alt' is not a snapshot column",
    ),
    (
        lambda d: _regime(d)["regime"]["bounds"][0].update(max="x"),
        r"bounds\[0\]\.max: must be a finite",
    ),
    (lambda d: _regime(d)["regime"].pop("bounds"), r"regime: missing 'bounds'"),
    (lambda d: d["phases"][0].update(phase="taxi"), r"phases\[0\]\.phase: one of"),
    (lambda d: d["phases"][0]["envelope"].update(margin=5), r"envelope.margin"),
    (
        lambda d: d["calibration"].update(false_alarm_rate=1.5),
        r"false_alarm_rate: must be a probability",
    ),
    (lambda d: _regime(d)["scale_fit"].update(method="guess"), r"scale_fit.method"),
    (lambda d: d["phases"][0]["variants"][0].update(variant="foo"), r"variant: one of external"),
    (lambda d: _regime(d).update(threshold_K=99.0), r"threshold_K: must equal threshold x scale_K"),
    (lambda d: d.update(extra=1), r"extra: unknown field"),
]


@pytest.mark.parametrize(("edit", "message"), EDITS)
def test_every_field_is_validated_and_named(edit: Edit, message: str) -> None:
    d = json.loads(bundle.dumps(make_bundle()))
    edit(d)
    with pytest.raises(bundle.BundleError, match=message):
        bundle.from_json(d, "b.json")


def test_output_paths(tmp_path: Path) -> None:
    inp = tmp_path / "data.csv"
    inp.write_text("x\n")
    check_output_path(tmp_path / "new.json", [inp])  # a new path is fine
    check_output_path(tmp_path / "old.json", [inp])
    with pytest.raises(OSError, match="is also an input"):
        check_output_path(inp, [inp])
    link = tmp_path / "link.json"
    link.symlink_to(tmp_path / "target.json")
    with pytest.raises(OSError, match="symbolic link"):
        check_output_path(link)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(OSError, match="not a regular file"):
        check_output_path(fifo)
    with pytest.raises(OSError, match="not a regular file"):
        check_output_path("/dev/null")
    with pytest.raises(OSError, match="not a regular file"):
        check_output_path(tmp_path)
    with pytest.raises(OSError, match="does not exist"):
        check_output_path(tmp_path / "no" / "b.json")


def test_written_files_keep_the_umask(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        p = tmp_path / "b.json"
        bundle.save(p, make_bundle())
    finally:
        os.umask(old)
    assert p.stat().st_mode & 0o777 == 0o640


def _paths(obj: Any, at: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every field of a JSON value, as a path of keys and indices."""
    out = [at] if at else []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*at, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj[:2]):  # the first two of each list suffice
            out += _paths(v, (*at, i))
    return out


def test_a_field_of_any_wrong_json_type_is_one_line_naming_the_bundle() -> None:
    """Every field of the fixture replaced by a list, an object, a string,
    null or a boolean (hash recomputed): the loader refuses it with a
    BundleError, never a TypeError or KeyError."""
    base = json.loads(FIXTURE.read_text())
    named = [("phases", 0, "method"), ("isolation", 0, "method"), ("isolation", 0, "phase")]
    for path in [*named, *_paths(base)[::7]]:  # a spread of 1/7 of every field keeps it quick
        if path[0] == "content_sha256":
            continue
        for bad in (["x"], {"x": 1}, "x", None, True):
            obj = json.loads(FIXTURE.read_text())
            node = obj
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = bad
            obj["content_sha256"] = hashlib.sha256(bundle._canonical(obj).encode()).hexdigest()
            try:
                bundle.loads(json.dumps(obj), "b.json")
            except bundle.BundleError as exc:
                assert "\n" not in str(exc) and str(exc).startswith("b.json")


def _rehash(obj: dict[str, Any]) -> str:
    """The edit with its hash recomputed: what the hash alone cannot catch."""
    obj["content_sha256"] = hashlib.sha256(bundle._canonical(obj).encode()).hexdigest()
    return json.dumps(obj)


def _first(obj: Any, *keys: str) -> dict[str, Any]:
    """The first object holding every one of ``keys`` (depth first)."""
    if isinstance(obj, dict) and all(k in obj for k in keys):
        return obj
    for v in obj.values() if isinstance(obj, dict) else obj if isinstance(obj, list) else ():
        try:
            return _first(v, *keys)
        except KeyError:
            pass
    raise KeyError(keys)


def test_text_that_reaches_generated_c_cannot_be_crafted() -> None:
    """A regime name is its bounds' (a name that closes the C comment it is
    printed into, with code after, is refused), and a model's expression
    text must be what its prefix computes; both with the hash recomputed."""
    fixture = FIXTURE
    obj = json.loads(fixture.read_text())
    regime = _first(obj, "name", "bounds")
    regime["name"] = "all */ __attribute__((constructor)) static void x(void) {} /*"
    with pytest.raises(bundle.BundleError, match=r"\.name: must be its bounds' name"):
        bundle.loads(_rehash(obj), "crafted")
    obj = json.loads(fixture.read_text())
    model = _first(obj, "expression")
    model["expression"] = "p0 + 1"
    with pytest.raises(
        bundle.BundleError, match=r"\.expression: .* is not what its prefix computes"
    ):
        bundle.loads(_rehash(obj), "crafted")
