"""One source for the fault list and the snapshot fields.

``jetfdi.snapshots`` (``FAULTS``, ``CONDITION_COLUMNS``, ``SENSOR_COLUMNS``,
``PHASES``) is the source. Each C library has one list per concept, an
X-macro in its public header, and every other C mention is made from that
list: libengine's X-macros ``ENGINE_FAULTS``, ``ENGINE_CONDITION_COLUMNS``
and ``ENGINE_SENSORS`` (``engine.h``: the enum, ``engine_snapshot``,
``engine_fault_name``, engine_sim's columns and messages), libfdi's
``FDI_FIELDS`` and ``FDI_FAULTS`` (``fdi_types.h``: the enums, the
benchmarks' CSV reader, the target's fault names). The two libraries do not
include each other, so each list is held equal to the Python tuples here, in
order, and so is every copy that remains: the enums as the preprocessor
expands them, the name tables as compiled, the ctypes mirrors of
``jetfdi.engine``, codegen's field names and the fields and faults of the
code it generates. A reorder or a rename in any of them fails a test.
"""

from __future__ import annotations

import ctypes
import re
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest
from jetfdi import bundle
from jetfdi import engine as engine_binding
from jetfdi.bundle import BOUND_COLUMNS, FAULT_NAMES
from jetfdi.snapshots import CONDITION_COLUMNS, FAULTS, NUMERIC, PHASES, SENSOR_COLUMNS
from jetfdi_codegen import golden
from jetfdi_codegen.c_expr import FIELD_MACRO
from jetfdi_codegen.generate import generate, write

ROOT = Path(__file__).resolve().parents[2]
ENGINE_H = ROOT / "libengine" / "include" / "engine.h"
FDI_INC = ROOT / "libfdi" / "include"
FIXTURE = ROOT / "tests" / "data" / "bundle_small_w10.json"
LIBENGINE = ROOT / "build" / "lib" / "libengine.so"
Run = Callable[..., subprocess.CompletedProcess[str]]

FIELDS = (*CONDITION_COLUMNS, *SENSOR_COLUMNS)


def x_list(path: Path, macro: str, item: str = "X") -> list[tuple[str, str]]:
    """The entries ``X(name, "label")`` of the list ``macro`` defined in
    ``path`` (``#define macro(X)``, or ``#define macro`` of ``item(...)``
    entries), in order."""
    text = path.read_text()
    head = rf"{macro}\(X\)" if item == "X" else macro
    m = re.search(rf"^#define {head}((?:[^\n]*\\\n)*[^\n]*)$", text, re.M)
    assert m is not None, f"{path.name}: no #define {head}"
    body = re.sub(r"/\*.*?\*/", " ", m.group(1).replace("\\\n", " "))
    entries = re.findall(rf'\b{item}\(\s*(\w+)\s*,\s*"([^"]*)"\s*\)', body)
    assert entries and len(entries) == body.count(f"{item}("), f"{path.name}: {macro}: unreadable"
    return entries


def preprocess(source: Path, *includes: Path, lang: str = "c") -> str:
    cmd = ["gcc", "-E", "-P", "-x", lang, *(f"-I{i}" for i in includes), str(source)]
    r = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    return r.stdout


def enum_of(expanded: str, name: str) -> list[str]:
    """The enumerators of ``typedef enum [tag] {...} name;`` as the
    preprocessor leaves them, in order; each must take the value of its
    position (no ``= k`` except ``= 0`` on the first)."""
    m = re.search(r"typedef\s+enum\s*\w*\s*\{([^}]*)\}\s*" + name + r"\s*;", expanded)
    assert m is not None, f"no enum {name}"
    out = []
    for i, item in enumerate(x.strip() for x in m.group(1).split(",") if x.strip()):
        ident, _, value = item.partition("=")
        assert value.strip() in ("", str(i)), f"{name}: {item} is not at its position {i}"
        out.append(ident.strip())
    return out


def strings_of(expanded: str, array: str) -> list[str]:
    """The string literals of the initializer of ``array`` (compiled text)."""
    m = re.search(re.escape(array) + r"\s*\[[^\]]*\]\s*=\s*\{([^}]*)\}", expanded)
    assert m is not None, f"no initializer of {array}"
    return re.findall(r'"([^"]*)"', m.group(1))


# ---- libengine ---------------------------------------------------------------------
def test_engine_h_lists_are_the_contract() -> None:
    faults = x_list(ENGINE_H, "ENGINE_FAULTS")
    assert [label for _, label in faults] == list(FAULTS)
    assert [e for e, _ in faults] == ["ENGINE_FAULT_" + f.upper() for f in FAULTS]
    sensors = x_list(ENGINE_H, "ENGINE_SENSORS")
    assert [c for _, c in sensors] == list(SENSOR_COLUMNS)
    assert [m for m, _ in sensors] == [c[0].lower() + c[1:] for c in SENSOR_COLUMNS]
    conditions = x_list(ENGINE_H, "ENGINE_CONDITION_COLUMNS")
    assert [c for _, c in conditions] == list(CONDITION_COLUMNS)


def test_engine_h_types_as_compiled() -> None:
    expanded = preprocess(ENGINE_H)
    assert enum_of(expanded, "engine_fault") == [
        *("ENGINE_FAULT_" + f.upper() for f in FAULTS),
        "ENGINE_FAULT_COUNT",
    ]
    assert enum_of(expanded, "engine_phase") == [
        *("ENGINE_PHASE_" + p.upper() for p in PHASES),
        "ENGINE_PHASE_COUNT",
    ]
    snap = re.search(r"typedef struct engine_snapshot \{([^}]*)\} engine_snapshot;", expanded)
    noise = re.search(r"typedef struct engine_noise \{([^}]*)\} engine_noise;", expanded)
    assert snap is not None and noise is not None
    members = re.findall(r"(\w+)\s*[;,]", snap.group(1))
    assert members == [c[0].lower() + c[1:] for c in SENSOR_COLUMNS]
    # engine_noise: one standard deviation per sensor, in engine_snapshot order.
    assert re.findall(r"(\w+)\s*[;,]", noise.group(1)) == [
        c.rsplit("_", 1)[0].lower() for c in SENSOR_COLUMNS
    ]
    count = re.search(r"#define ENGINE_SENSOR_COUNT (\d+)", ENGINE_H.read_text())
    assert count is not None and int(count.group(1)) == len(SENSOR_COLUMNS)


def struct_members(expanded: str, name: str) -> list[str]:
    """The member names of ``typedef struct name {...} name;`` as compiled."""
    m = re.search(r"typedef struct " + name + r" \{([^}]*)\} " + name + ";", expanded)
    assert m is not None, f"no struct {name}"
    decls = [d.strip() for d in m.group(1).split(";") if d.strip()]
    out = []
    for d in decls:
        out += [re.sub(r"\[.*", "", v).strip().split()[-1] for v in d.split(",")]
    return out


def test_the_ctypes_mirrors_are_engine_h() -> None:
    assert [f for f, _ in engine_binding.Snapshot._fields_] == [
        m for m, _ in x_list(ENGINE_H, "ENGINE_SENSORS")
    ]
    expanded = preprocess(ENGINE_H)
    for struct, mirror in (
        ("engine_fleet_config", [f for f, _ in engine_binding.FleetConfig._fields_]),
        ("engine_fleet_life", [f for f, _ in engine_binding.FleetLife._fields_]),
        ("engine_fleet_sample", list(engine_binding.FLEET_SAMPLE_DTYPE.names or ())),
    ):
        assert struct_members(expanded, struct) == mirror, struct
    kinds = x_list(ENGINE_H, "ENGINE_FLEET_FAULT_KINDS")
    assert [label for _, label in kinds] == list(engine_binding.FLEET_FAULT_KINDS)
    assert enum_of(expanded, "engine_fleet_fault_kind") == [
        *(e for e, _ in kinds),
        "ENGINE_FLEET_FAULT_KIND_COUNT",
    ]
    assert [f for f, _ in engine_binding.Noise._fields_] == [
        c.rsplit("_", 1)[0].lower() for c in SENSOR_COLUMNS
    ]
    assert len(x_list(ENGINE_H, "ENGINE_FAULTS")) == engine_binding.N_FAULTS


def test_libengine_names_its_faults_in_the_contract_order() -> None:
    if not LIBENGINE.exists():
        pytest.fail(f"{LIBENGINE} missing: run `make` first")
    lib = ctypes.CDLL(str(LIBENGINE))
    lib.engine_fault_name.restype = ctypes.c_char_p
    lib.engine_fault_name.argtypes = [ctypes.c_int]
    lib.engine_fault_from_name.restype = ctypes.c_int
    lib.engine_fault_from_name.argtypes = [ctypes.c_char_p]
    names = [lib.engine_fault_name(i) for i in range(len(FAULTS) + 1)]
    assert names == [*(f.encode() for f in FAULTS), None]
    assert [lib.engine_fault_from_name(f.encode()) for f in FAULTS] == list(range(len(FAULTS)))


def test_engine_sim_writes_and_names_the_contract(engine_sim: Run) -> None:
    gen = engine_sim("generate", "--phase", "takeoff", "--n", "1", "--seed", "1")
    assert gen.returncode == 0, gen.stderr
    head = gen.stdout.splitlines()[0].split(",")
    assert head == ["phase", *FIELDS, "fault", "severity_pct", "flight"]
    point = engine_sim("point", "--alt", "0", "--mach", "0.2", "--tamb", "288", "--wf", "1.5")
    assert point.returncode == 0, point.stderr
    keys = [line.split(",")[0] for line in point.stdout.splitlines()[1:]]
    assert keys[: len(FIELDS)] == list(FIELDS)
    fleet = engine_sim("fleet", "--engines", "1", "--flights", "1", "--fault-share", "0")
    assert fleet.returncode == 0, fleet.stderr
    fleet_head = fleet.stdout.splitlines()[0].split(",")
    assert fleet_head == list(engine_binding.FLEET_COLUMNS) == [
        "engine", "flight", "phase", *FIELDS, "fault", "severity_pct", "fault_kind",
        "sensor_sigmas", "onset_flight", "wash", *(f"scatter_{f}_pct" for f in FAULTS[1:]),
        *(f"deter_{f}_pct" for f in FAULTS[1:]),
    ]  # fmt: skip
    assert list(engine_binding.Engine().fleet(0, 1, 1, fault_share=0.0)) == fleet_head
    usage = engine_sim("--help")
    faults = [ln for ln in (usage.stdout + usage.stderr).splitlines() if ln.startswith("faults:")]
    assert faults == ["faults: " + " ".join(FAULTS)]
    bad = engine_sim("generate", "--phase", "takeoff", "--fault", "XX", "--n", "1", "--seed", "1")
    assert bad.returncode == 2
    assert "must be one of " + " ".join(FAULTS) + " (got 'XX')" in bad.stderr


# ---- libfdi and codegen ------------------------------------------------------------
@pytest.fixture(scope="module")
def gen(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The C generated from the fixture bundle."""
    d = tmp_path_factory.mktemp("gen")
    write(generate(FIXTURE), d)
    return d


def test_fdi_types_lists_are_the_contract() -> None:
    h = FDI_INC / "fdi_types.h"
    fields = x_list(h, "FDI_FIELDS", "FDI_FIELD")
    assert [c for _, c in fields] == list(FIELDS) == list(BOUND_COLUMNS)
    assert [e for e, _ in fields] == ["FDI_" + c.upper() for c in FIELDS]
    faults = x_list(h, "FDI_FAULTS", "FDI_FAULT")
    assert [label for _, label in faults] == list(FAULTS)
    assert [e for e, _ in faults] == ["FDI_FAULT_" + f.upper() for f in FAULTS]
    assert FAULTS[1:] == FAULT_NAMES


def test_fdi_types_enums_as_compiled() -> None:
    expanded = preprocess(FDI_INC / "fdi_types.h")
    assert enum_of(expanded, "fdi_field") == [*("FDI_" + c.upper() for c in FIELDS), "FDI_N_FIELDS"]
    assert enum_of(expanded, "fdi_fault") == [
        *("FDI_FAULT_" + f.upper() for f in FAULTS),
        "FDI_N_FAULTS",
    ]
    assert enum_of(expanded, "fdi_phase") == [
        *("FDI_PHASE_" + p.upper() for p in PHASES),
        "FDI_N_PHASE_IDS",
    ]


def test_the_name_tables_of_the_target_and_the_benchmarks(gen: Path) -> None:
    target = ROOT / "libfdi" / "target" / "mps2-an386"
    main_c = preprocess(target / "main.c", FDI_INC, gen, ROOT / "tests" / "fdi", target)
    assert strings_of(main_c, "fault_names") == list(FAULTS)
    bench = preprocess(ROOT / "libfdi" / "bench" / "bench_csv.h", FDI_INC)
    assert strings_of(bench, "bench_column_names") == list(FIELDS)


def test_codegen_names_fields_and_faults_as_fdi_types(gen: Path) -> None:
    enumerators = [e for e, _ in x_list(FDI_INC / "fdi_types.h", "FDI_FIELDS", "FDI_FIELD")]
    assert list(FIELD_MACRO) == list(FIELDS)
    assert list(FIELD_MACRO.values()) == enumerators
    assert golden.FIELDS == FIELDS
    src = (gen / "fdi_model.c").read_text()
    # Every normalised input names its enumerator and, in a comment, its column.
    joined = re.sub(r"\n\s+", " ", src)  # statements wrapped over lines, as one
    pairs = re.findall(r"f\[(FDI_\w+)\] - [^;]*; /\* (\w+) \*/", joined)
    assert len(pairs) > 10
    for macro, column in pairs:
        assert enumerators.index(macro) == FIELDS.index(column), (macro, column)
    # Every tree leaf is the enumerator of the bundle's fault, in fdi_types.h's list.
    fault_enums = [e for e, _ in x_list(FDI_INC / "fdi_types.h", "FDI_FAULTS", "FDI_FAULT")]
    leaves = re.findall(r"\.leaf = \{\(uint8_t\)(\w+), \(uint8_t\)(\w+)\}", src)
    b = bundle.load(FIXTURE)
    want = []
    for iso in b.isolation:
        for nd in iso.nodes:
            for child, cls in ((nd.child_a, nd.a), (nd.child_b, nd.b)):
                want.append("none" if child is not None else cls[0])
    assert [fault_enums.index(e) for pair in leaves for e in pair] == [
        FAULTS.index(f) for f in want
    ]


def test_libfdi_standard_day_constants_are_jetfdi_corrected() -> None:
    """fdi.c's ISA pressure pieces are jetfdi.corrected's, number for number."""
    from jetfdi import corrected

    src = (ROOT / "libfdi" / "src" / "fdi.c").read_text()
    for name, coef in (
        ("fdi_isa_troposphere", corrected.TROPOSPHERE_COEF),
        ("fdi_isa_stratosphere", corrected.STRATOSPHERE_COEF),
    ):
        body = re.search(rf"{name}\[(\d+)\] = \{{(.*?)\}};", src, re.S)
        assert body is not None, name
        got = [float(v) for v in re.findall(r"\(fdi_real\)([-0-9.e+]+)", body.group(2))]
        assert int(body.group(1)) == len(coef) and tuple(got) == coef, name
    lo1, hi1 = corrected.TROPOSPHERE
    lo2, hi2 = corrected.STRATOSPHERE
    assert f"(h - (fdi_real){lo1:.0f}) / (fdi_real){hi1 - lo1:.0f}" in src
    assert f"(h - (fdi_real){lo2:.0f}) / (fdi_real){hi2 - lo2:.0f}" in src
    assert f"h <= (fdi_real){hi1:.0f}" in src
    assert f"/ (fdi_real){corrected.T_REF_K}" in src
    assert f"(fdi_real){corrected.RAM_COEF} * m" in src


def test_libfdi_plausible_ranges_are_the_csv_readers() -> None:
    """fdi.c's step 1 refuses what jetfdi.snapshots.PLAUSIBLE refuses, field
    by field in fdi_field order (the double literal of each pair)."""
    from jetfdi.snapshots import PLAUSIBLE

    src = (ROOT / "libfdi" / "src" / "fdi.c").read_text()
    body = re.search(r"fdi_plausible\[FDI_N_FIELDS\]\[2\] = \{(.*?)\n\s*\};", src, re.DOTALL)
    assert body is not None
    rows = re.findall(
        r"\{FDI_K\([^,]+, ([-0-9.e+]+)\), FDI_K\([^,]+, ([-0-9.e+]+)\)\},\s*/\* (\w+) \*/",
        body.group(1),
    )
    fields = [c for c in NUMERIC if c != "severity_pct"]
    assert [r[2] for r in rows] == fields
    for lo, hi, c in rows:
        assert (float(lo), float(hi)) == PLAUSIBLE[c], c
