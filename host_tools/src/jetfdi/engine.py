"""ctypes binding to libengine (``libengine/include/engine.h``).

The structs below mirror the C header. At load time the library's
``engine_api_version()`` must equal ``API_VERSION`` (the version this binding
was written for), its engine models must be ``MODELS``, and the struct sizes
are checked against ``engine_abi_sizeof``: a library that the binding does not
match fails loudly instead of reading garbage.

The shared library is found through ``$JETFDI_LIBENGINE`` or, in a source
checkout, at ``build/lib/libengine.so`` (``make`` builds it).
"""

from __future__ import annotations

import ctypes as C
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from jetfdi.snapshots import CONDITION_COLUMNS, FAULTS, PHASES, SENSOR_COLUMNS

# ENGINE_API_VERSION of engine.h that this binding mirrors.
API_VERSION = 5
# The library's engine models (engine_model_at order; checked on load); the
# first is the default.
MODELS: tuple[str, ...] = ("reference", "regional")

N_SENSORS = len(SENSOR_COLUMNS)
N_FAULTS = len(FAULTS)
N_STATIONS = 12
N_UNKNOWNS = 8
STATUS_OK = 0
STATUS_OFF_MAP = 7  # ENGINE_ERR_OFF_MAP: converged, but outside a component map


def _doubles(*names: str) -> list[tuple[str, type]]:
    return [(n, C.c_double) for n in names]


class Conditions(C.Structure):
    _fields_ = _doubles("alt_m", "mach", "tamb_K", "wf_kgps")


class Health(C.Structure):
    _fields_ = [("severity_pct", C.c_double * N_FAULTS)]


class Snapshot(C.Structure):
    _fields_ = _doubles(
        "wf_kgps",
        "n1_rpm",
        "n2_rpm",
        "t_lpc_K",
        "p_lpc_Pa",
        "t_hpc_K",
        "p_hpc_Pa",
        "t_hpt_K",
        "p_hpt_Pa",
        "t_lpt_K",
        "p_lpt_Pa",
    )


class Station(C.Structure):
    _fields_ = _doubles("w_kgps", "tt_K", "pt_Pa", "far", "ht_Jpkg")


class MapPoint(C.Structure):
    _fields_ = _doubles("nc_rel", "beta", "wc_kgps", "pr", "eff", "surge_margin")


class Point(C.Structure):
    _fields_ = [
        ("sensors", Snapshot),
        ("st", Station * N_STATIONS),
        ("fan", MapPoint),
        ("lpc", MapPoint),
        ("hpc", MapPoint),
        ("hpt", MapPoint),
        ("lpt", MapPoint),
        *_doubles(
            "bpr",
            "pamb_Pa",
            "power_fan_W",
            "power_lpc_W",
            "power_hpc_W",
            "power_hpt_W",
            "power_lpt_W",
            "thrust_N",
            "core_nozzle_choked",
            "bypass_nozzle_choked",
        ),
        ("iterations", C.c_int),
        ("residual_evals", C.c_int),
        ("residual_norm", C.c_double),
    ]


DESIGN_FIELDS: tuple[str, ...] = (
    "w2_kgps",
    "bpr",
    "fan_pr",
    "lpc_pr",
    "hpc_pr",
    "t4_K",
    "eff_fan",
    "eff_lpc",
    "eff_hpc",
    "eff_hpt",
    "eff_lpt",
    "n1_rpm",
    "n2_rpm",
    "wf_kgps",
    "opr",
    "hpt_pr",
    "lpt_pr",
    "thrust_N",
    "t3_K",
    "t45_K",
    "t5_K",
    "a_core_m2",
    "a_bypass_m2",
    "wc_fan",
    "wc_lpc",
    "wc_hpc",
    "wc_hpt",
    "wc_lpt",
    "ncd_fan",
    "ncd_lpc",
    "ncd_hpc",
    "ncd_hpt",
    "ncd_lpt",
    "dh_hpt",
    "dh_lpt",
    "wc_duct24",
    "wc_burner",
    "wc_duct5",
    "wc_duct13",
    "inertia_lp_kgm2",
    "inertia_hp_kgm2",
)


class Design(C.Structure):
    _fields_ = _doubles(*DESIGN_FIELDS)


class SolverOptions(C.Structure):
    _fields_ = [
        ("max_iterations", C.c_int),
        ("tolerance", C.c_double),
        ("warm_start", C.c_int),
        ("start_table", C.c_int),
    ]


class EngineStruct(C.Structure):
    _fields_ = [
        ("design", Design),
        ("options", SolverOptions),
        ("warm_x", C.c_double * N_UNKNOWNS),
        ("warm_jac", C.c_double * (N_UNKNOWNS * N_UNKNOWNS)),
        ("warm_valid", C.c_int),
        ("jac_valid", C.c_int),
        ("model", C.c_int),
        ("magic", C.c_uint32),
    ]


ENVELOPE_FIELDS: tuple[str, ...] = (
    "alt_min_m",
    "alt_max_m",
    "mach_min",
    "mach_max",
    "tamb_min_K",
    "tamb_max_K",
    "isa_dev_min_K",
    "isa_dev_max_K",
    "wf_min_kgps",
    "wf_max_kgps",
    "wfc_min_rel",
    "wfc_max_rel",
)


class Envelope(C.Structure):
    _fields_ = _doubles(*ENVELOPE_FIELDS)


class Rng(C.Structure):
    _fields_ = [("s", C.c_uint64 * 4)]


class Noise(C.Structure):
    _fields_ = _doubles(
        "wf", "n1", "n2", "t_lpc", "p_lpc", "t_hpc", "p_hpc", "t_hpt", "p_hpt", "t_lpt", "p_lpt"
    )


class Sampler(C.Structure):
    _fields_ = [
        ("phase", C.c_int),
        ("fault", C.c_int),
        ("severity_pct", C.c_double),
        ("onset", C.c_longlong),
        ("noise_on", C.c_int),
        ("noise", Noise),
        ("rng", Rng),
        ("noise_rng", Rng),
        ("row", C.c_longlong),
        ("redraws", C.c_longlong),
    ]


FLEET_FIELDS: tuple[tuple[str, type], ...] = (
    ("seed", C.c_uint64),
    ("flights", C.c_longlong),
    ("noise", C.c_int),
    ("scatter_sd_pct", C.c_double),
    ("scatter_clip_sd", C.c_double),
    ("scatter_scale", C.c_double),
    ("deterioration_pct_per_1000", C.c_double * N_FAULTS),
    ("deterioration_spread", C.c_double),
    ("deterioration_scale", C.c_double),
    ("fouling_share", C.c_double),
    ("wash_every", C.c_longlong),
    ("wash_recovery", C.c_double),
    ("fault_share", C.c_double),
    ("sensor_fault_share", C.c_double),
    ("first_onset", C.c_longlong),
    ("severity_min_pct", C.c_double),
    ("severity_max_pct", C.c_double),
    ("sensor_sigmas_min", C.c_double),
    ("sensor_sigmas_max", C.c_double),
    ("drift_share", C.c_double),
    ("drift_flights", C.c_longlong),
)


class FleetConfig(C.Structure):
    """engine_fleet_config: a fleet's settings (libengine/README.md, "Fleet")."""

    _fields_ = list(FLEET_FIELDS)


class FleetLife(C.Structure):
    _fields_ = [
        ("index", C.c_longlong),
        ("key", C.c_uint64),
        ("scatter_pct", C.c_double * N_FAULTS),
        ("erosion_pct_per_flight", C.c_double * N_FAULTS),
        ("fouling_pct_per_flight", C.c_double * N_FAULTS),
        ("fault_kind", C.c_int),
        ("fault", C.c_int),
        ("sensor", C.c_int),
        ("severity_pct", C.c_double),
        ("sensor_sigmas", C.c_double),
        ("onset_flight", C.c_longlong),
    ]


# engine_fleet_fault_kind's labels (ENGINE_FLEET_FAULT_KINDS, in order).
FLEET_FAULT_KINDS: tuple[str, ...] = ("none", "component", "bias", "drift")
# The fleet CSV's columns (engine_sim fleet), in order; Engine.fleet's keys.
FLEET_COLUMNS: tuple[str, ...] = (
    "engine",
    "flight",
    "phase",
    *CONDITION_COLUMNS,
    *SENSOR_COLUMNS,
    "fault",
    "severity_pct",
    "fault_kind",
    "sensor_sigmas",
    "onset_flight",
    "wash",
    *(f"scatter_{f}_pct" for f in FAULTS[1:]),
    *(f"deter_{f}_pct" for f in FAULTS[1:]),
)
# numpy mirror of engine_fleet_sample, filled in place by engine_fleet_fill.
FLEET_SAMPLE_DTYPE = np.dtype(
    [
        ("engine", np.int64),
        ("flight", np.int64),
        ("phase", np.int32),
        ("cond", np.float64, 4),
        ("measured", np.float64, N_SENSORS),
        ("clean", np.float64, N_SENSORS),
        ("fault_kind", np.int32),
        ("fault", np.int32),
        ("sensor", np.int32),
        ("severity_pct", np.float64),
        ("sensor_sigmas", np.float64),
        ("onset_flight", np.int64),
        ("wash", np.int32),
        ("scatter_pct", np.float64, N_FAULTS),
        ("deterioration_pct", np.float64, N_FAULTS),
        ("redraws", np.int32),
    ],
    align=True,
)

# numpy mirror of engine_sample, so a batch is filled in place by C.
SAMPLE_DTYPE = np.dtype(
    [
        ("cond", np.float64, 4),
        ("measured", np.float64, N_SENSORS),
        ("clean", np.float64, N_SENSORS),
        ("fault", np.int32),
        ("severity_pct", np.float64),
    ],
    align=True,
)

_MIRRORS: dict[str, int] = {
    "engine": C.sizeof(EngineStruct),
    "engine_conditions": C.sizeof(Conditions),
    "engine_health": C.sizeof(Health),
    "engine_snapshot": C.sizeof(Snapshot),
    "engine_station": C.sizeof(Station),
    "engine_map_point": C.sizeof(MapPoint),
    "engine_point": C.sizeof(Point),
    "engine_design": C.sizeof(Design),
    "engine_rng": C.sizeof(Rng),
    "engine_noise": C.sizeof(Noise),
    "engine_envelope": C.sizeof(Envelope),
    "engine_sampler": C.sizeof(Sampler),
    "engine_sample": SAMPLE_DTYPE.itemsize,
    "engine_fleet_config": C.sizeof(FleetConfig),
    "engine_fleet_life": C.sizeof(FleetLife),
    "engine_fleet_sample": FLEET_SAMPLE_DTYPE.itemsize,
}


class EngineError(RuntimeError):
    """A libengine call returned a non-OK status."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status


def _find_library() -> Path:
    env = os.environ.get("JETFDI_LIBENGINE")
    if env:
        return Path(env)
    for parent in Path(__file__).resolve().parents:
        candidate = parent / "build" / "lib" / "libengine.so"
        if candidate.exists():
            return candidate
    raise FileNotFoundError(
        "libengine.so not found: run `make` at the repository root, "
        "or set JETFDI_LIBENGINE to the library's path"
    )


_lib: C.CDLL | None = None


def _check_api_version(lib: C.CDLL, path: Path) -> None:
    try:
        fn = lib.engine_api_version
    except AttributeError:
        native = 1  # engine_api_version() came with version 2
    else:
        fn.restype = C.c_int
        fn.argtypes = []
        native = int(fn())
    if native != API_VERSION:
        raise ImportError(
            f"jetfdi.engine: {path} has libengine API version {native}, but this binding "
            f"was written for version {API_VERSION}: rebuild the library from the same "
            "checkout (`make engine`) or point JETFDI_LIBENGINE at a matching one"
        )


def library() -> C.CDLL:
    """Load libengine once, check its API version, declare its signatures and
    check the engine models and struct mirrors."""
    global _lib
    if _lib is not None:
        return _lib
    path = _find_library()
    lib = C.CDLL(str(path))
    _check_api_version(lib, path)
    p = C.POINTER
    sigs: dict[str, tuple[object, list[object]]] = {
        "engine_init": (C.c_int, [p(EngineStruct)]),
        "engine_init_model": (C.c_int, [p(EngineStruct), C.c_char_p]),
        "engine_init_file": (
            C.c_int,
            [p(EngineStruct), C.c_char_p, C.c_char_p, C.c_char_p, C.c_ulong],
        ),
        "engine_model_name": (C.c_char_p, [p(EngineStruct)]),
        "engine_model_count": (C.c_int, []),
        "engine_model_at": (C.c_char_p, [C.c_int]),
        "engine_envelope_of": (C.c_int, [p(EngineStruct), C.c_int, p(Envelope)]),
        "engine_solve": (C.c_int, [p(EngineStruct), p(Conditions), p(Health), p(Point)]),
        "engine_solve_many": (
            C.c_int,
            [p(EngineStruct), C.c_void_p, p(Health), C.c_longlong, C.c_void_p, C.c_void_p],
        ),
        "engine_status_str": (C.c_char_p, [C.c_int]),
        "engine_abi_sizeof": (C.c_ulong, [C.c_char_p]),
        "engine_sampler_init": (
            C.c_int,
            [p(Sampler), C.c_int, C.c_int, C.c_double, C.c_longlong, C.c_int, C.c_uint64],
        ),
        "engine_sampler_fill": (
            C.c_int,
            [p(EngineStruct), p(Sampler), C.c_void_p, C.c_longlong, p(C.c_longlong)],
        ),
        "engine_signatures": (
            C.c_int,
            [p(EngineStruct), C.c_int, C.c_double, C.c_longlong, C.c_uint64, C.c_void_p],
        ),
        "engine_conditions_isa": (
            C.c_int,
            [C.c_double, C.c_double, C.c_double, C.c_double, p(Conditions)],
        ),
        "engine_fleet_config_default": (None, [p(FleetConfig)]),
        "engine_fleet_config_check": (C.c_int, [p(FleetConfig), C.c_char_p, C.c_ulong]),
        "engine_fleet_fill": (
            C.c_int,
            [
                p(EngineStruct),
                p(FleetConfig),
                C.c_longlong,
                C.c_longlong,
                C.c_void_p,
                p(C.c_longlong),
            ],
        ),
        "engine_gas_h": (C.c_double, [C.c_double, C.c_double]),
        "engine_gas_cp": (C.c_double, [C.c_double, C.c_double]),
        "engine_gas_phi": (C.c_double, [C.c_double, C.c_double]),
    }
    for name, (restype, argtypes) in sigs.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes
    for name, size in _MIRRORS.items():
        native = lib.engine_abi_sizeof(name.encode())
        if native != size:
            raise ImportError(
                f"jetfdi.engine: struct {name} is {native} bytes in libengine but {size} in "
                "the Python mirror: update host_tools/src/jetfdi/engine.py to match engine.h"
            )
    native_models = tuple(lib.engine_model_at(i).decode() for i in range(lib.engine_model_count()))
    if native_models != MODELS:
        raise ImportError(
            f"jetfdi.engine: {path} has the engine models {', '.join(native_models)}, but "
            f"this binding lists {', '.join(MODELS)}: update MODELS in "
            "host_tools/src/jetfdi/engine.py"
        )
    _lib = lib
    return lib


def status_message(status: int) -> str:
    msg: bytes = library().engine_status_str(status)
    return msg.decode()


def _check(status: int, what: str) -> None:
    if status != STATUS_OK:
        raise EngineError(status, f"{what}: {status_message(status)}")


def is_engine_file(model: str) -> bool:
    """An --engine value that names an engine file (a path, or NAME.engine),
    not a built-in model: the rule engine_sim follows too."""
    return model not in MODELS and (os.sep in model or model.endswith(".engine"))


def _index(name: str, names: tuple[str, ...], what: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise ValueError(f"unknown {what} {name!r}; expected one of {', '.join(names)}") from None


@dataclass(frozen=True)
class OperatingPoint:
    """A converged operating point: the sensors (contract column names) and extras."""

    sensors: dict[str, float]
    bpr: float
    thrust_N: float
    iterations: int
    residual_norm: float
    raw: Point


@dataclass(frozen=True)
class Snapshots:
    """A generated batch: columns by contract name, plus the truth of each row."""

    phase: str
    conditions: npt.NDArray[np.float64]  # (n, 3): H_m, Mach, Tamb_K
    measured: npt.NDArray[np.float64]  # (n, 11) in SENSOR_COLUMNS order, with noise
    clean: npt.NDArray[np.float64]  # (n, 11) noise-free
    fault: list[str]
    severity_pct: npt.NDArray[np.float64]
    redraws: int
    model: str = MODELS[0]  # the engine model that made the batch

    def column(self, name: str, clean: bool = False) -> npt.NDArray[np.float64]:
        if name in CONDITION_COLUMNS:
            return self.conditions[:, CONDITION_COLUMNS.index(name)]
        data = self.clean if clean else self.measured
        return data[:, _index(name, SENSOR_COLUMNS, "column")]


def fleet_defaults() -> dict[str, object]:
    """The fleet settings engine_fleet_config_default gives (every field of
    engine_fleet_config; deterioration_pct_per_1000 as {fault: rate})."""
    cfg = FleetConfig()
    library().engine_fleet_config_default(C.byref(cfg))
    out: dict[str, object] = {}
    for name, _ in FLEET_FIELDS:
        v = getattr(cfg, name)
        if name == "deterioration_pct_per_1000":
            out[name] = {f: float(v[i]) for i, f in enumerate(FAULTS) if i > 0}
        else:
            out[name] = v
    return out


def fleet_config(
    flights: int, seed: int = 0, noise: bool = True, **settings: object
) -> FleetConfig:
    """engine_fleet_config: the defaults, then the given fields (names as in
    engine.h; deterioration_pct_per_1000 as {fault: rate} or 8 rates), checked
    by the library: ValueError naming the field otherwise."""
    cfg = FleetConfig()
    lib = library()
    lib.engine_fleet_config_default(C.byref(cfg))
    cfg.flights = flights
    cfg.seed = seed
    cfg.noise = 1 if noise else 0
    names = {n for n, _ in FLEET_FIELDS} - {"seed", "flights", "noise"}
    for name, value in settings.items():
        if name not in names:
            raise ValueError(
                f"unknown fleet setting {name!r}; expected one of {', '.join(sorted(names))}"
            )
        if name == "deterioration_pct_per_1000":
            rates = cfg.deterioration_pct_per_1000
            if isinstance(value, Mapping):
                for fault, rate in value.items():
                    i = _index(str(fault), FAULTS, "fault")
                    if i == 0:
                        raise ValueError("fault 'none' has no deterioration rate")
                    rates[i] = float(rate)
            else:
                seq = list(value)  # type: ignore[call-overload]
                if len(seq) != N_FAULTS - 1:
                    raise ValueError(f"{name}: give {N_FAULTS - 1} rates (got {len(seq)})")
                for i, rate in enumerate(seq, start=1):
                    rates[i] = float(rate)
        else:
            setattr(cfg, name, value)
    err = C.create_string_buffer(320)
    if lib.engine_fleet_config_check(C.byref(cfg), err, 320) != STATUS_OK:
        raise ValueError(f"fleet: {err.value.decode()}")
    return cfg


def _fleet_columns(rows: npt.NDArray[np.void]) -> dict[str, npt.NDArray[np.generic]]:
    """The fleet CSV's columns of filled engine_fleet_sample rows."""
    sensor = rows["sensor"]
    fault = np.where(
        sensor >= 0,
        np.asarray(SENSOR_COLUMNS)[np.maximum(sensor, 0)],
        np.asarray(FAULTS)[rows["fault"]],
    )
    out: dict[str, npt.NDArray[np.generic]] = {
        "engine": rows["engine"].astype(np.int64),
        "flight": rows["flight"].astype(np.int64),
        "phase": np.asarray(PHASES)[rows["phase"]],
    }
    for i, col in enumerate(CONDITION_COLUMNS):
        out[col] = rows["cond"][:, i].copy()
    for i, col in enumerate(SENSOR_COLUMNS):
        out[col] = rows["measured"][:, i].copy()
    out["fault"] = fault
    out["severity_pct"] = rows["severity_pct"].copy()
    out["fault_kind"] = np.asarray(FLEET_FAULT_KINDS)[rows["fault_kind"]]
    out["sensor_sigmas"] = rows["sensor_sigmas"].copy()
    out["onset_flight"] = rows["onset_flight"].astype(np.int64)
    out["wash"] = rows["wash"].astype(np.int64)
    for i, f in enumerate(FAULTS[1:], start=1):
        out[f"scatter_{f}_pct"] = rows["scatter_pct"][:, i].copy()
    for i, f in enumerate(FAULTS[1:], start=1):
        out[f"deter_{f}_pct"] = rows["deterioration_pct"][:, i].copy()
    return out


class Engine:
    """One simulator instance of an engine model (``MODELS``; its own design
    point, envelopes and warm start). Not thread-safe; make one per thread."""

    def __init__(self, model: str = MODELS[0]) -> None:
        """A built-in model by name, or an engine file by its path (a user's
        design point and envelopes: libengine/README.md, "Engine files")."""
        self._lib = library()
        self._eng = EngineStruct()
        if is_engine_file(model):
            from jetfdi.outputs import NotRegularFileError, read_input

            try:
                text = read_input(model)
            except NotRegularFileError as exc:
                raise ValueError(f"{model}: {exc.why}") from None
            except OSError as exc:
                raise ValueError(f"{model}: cannot read the engine file: {exc.strerror}") from None
            err = C.create_string_buffer(320)
            st = self._lib.engine_init_file(C.byref(self._eng), text, model.encode(), err, 320)
            if st != STATUS_OK:
                raise ValueError(err.value.decode(errors="replace"))
            return
        _index(model, MODELS, "engine model")
        _check(self._lib.engine_init_model(C.byref(self._eng), model.encode()), "engine_init_model")

    def __repr__(self) -> str:
        return f"Engine({self.model!r})"

    @property
    def model(self) -> str:
        """Name of the engine model, as the library reports it."""
        name: bytes = self._lib.engine_model_name(C.byref(self._eng))
        return name.decode()

    @property
    def design(self) -> dict[str, float]:
        d = self._eng.design
        return {name: float(getattr(d, name)) for name in DESIGN_FIELDS}

    def envelope(self, phase: str) -> dict[str, float]:
        """The model's envelope of a phase (engine_envelope fields, SI units);
        the operating points of ``generate`` and ``signatures`` are drawn over it."""
        env = Envelope()
        status = self._lib.engine_envelope_of(
            C.byref(self._eng), _index(phase, PHASES, "phase"), C.byref(env)
        )
        _check(status, f"envelope(phase={phase})")
        return {name: float(getattr(env, name)) for name in ENVELOPE_FIELDS}

    @staticmethod
    def _health(faults: Mapping[str, float] | None) -> Health:
        health = Health()
        for name, sev in (faults or {}).items():
            i = _index(name, FAULTS, "fault")
            if i == 0:
                raise ValueError("fault 'none' takes no severity")
            health.severity_pct[i] = sev
        return health

    def solve(
        self,
        alt_m: float,
        mach: float,
        tamb_K: float,
        wf_kgps: float,
        faults: Mapping[str, float] | None = None,
    ) -> OperatingPoint:
        """Matched operating point; raises EngineError on any non-OK status."""
        cond = Conditions(alt_m, mach, tamb_K, wf_kgps)
        health = self._health(faults)
        out = Point()
        status = self._lib.engine_solve(
            C.byref(self._eng), C.byref(cond), C.byref(health), C.byref(out)
        )
        _check(status, f"engine_solve(H={alt_m}, M={mach}, Tamb={tamb_K}, Wf={wf_kgps})")
        sensors = {
            col: float(getattr(out.sensors, f))
            for col, f in zip(SENSOR_COLUMNS, [f for f, _ in Snapshot._fields_], strict=True)
        }
        return OperatingPoint(
            sensors, out.bpr, out.thrust_N, out.iterations, out.residual_norm, out
        )

    def solve_many(
        self, conditions: npt.NDArray[np.float64], faults: Mapping[str, float] | None = None
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
        """Sensors (n, 11) and statuses (n,) at rows (H_m, Mach, Tamb_K, Wf_kgps)."""
        cond = np.ascontiguousarray(conditions, dtype=np.float64)
        if cond.ndim != 2 or cond.shape[1] != 4:
            raise ValueError(f"conditions must be (n, 4): got {cond.shape}")
        health = self._health(faults)
        out = np.zeros((len(cond), N_SENSORS), dtype=np.float64)
        status = np.zeros(len(cond), dtype=np.int32)
        self._lib.engine_solve_many(
            C.byref(self._eng),
            cond.ctypes.data,
            C.byref(health),
            len(cond),
            out.ctypes.data,
            status.ctypes.data,
        )
        return out, status

    def solve_isa(
        self,
        alt_m: float,
        mach: float,
        isa_dev_K: float,
        wf_kgps: float,
        faults: Mapping[str, float] | None = None,
    ) -> OperatingPoint:
        """As ``solve``, with the ambient temperature as an offset from ISA."""
        cond = Conditions()
        status = self._lib.engine_conditions_isa(alt_m, mach, isa_dev_K, wf_kgps, C.byref(cond))
        _check(status, f"ISA conditions at H={alt_m}, ISA{isa_dev_K:+g} K")
        return self.solve(cond.alt_m, cond.mach, cond.tamb_K, cond.wf_kgps, faults)

    def generate(
        self,
        phase: str,
        n: int,
        seed: int,
        fault: str = "none",
        severity_pct: float = 0.0,
        noise: bool = True,
        onset: int = 0,
    ) -> Snapshots:
        """The same rows as ``engine_sim generate --engine MODEL`` with the same
        arguments, in memory (operating points over this model's envelope)."""
        if n < 1:
            raise ValueError(f"n must be >= 1 (got {n})")
        sampler = Sampler()
        status = self._lib.engine_sampler_init(
            C.byref(sampler),
            _index(phase, PHASES, "phase"),
            _index(fault, FAULTS, "fault"),
            severity_pct,
            onset,
            1 if noise else 0,
            seed,
        )
        _check(status, f"sampler(phase={phase}, fault={fault}, severity={severity_pct})")
        rows = np.zeros(n, dtype=SAMPLE_DTYPE)
        done = C.c_longlong(0)
        status = self._lib.engine_sampler_fill(
            C.byref(self._eng), C.byref(sampler), rows.ctypes.data, n, C.byref(done)
        )
        _check(status, f"generate row {done.value + 1}")
        return Snapshots(
            phase=phase,
            conditions=rows["cond"][:, :3].copy(),
            measured=rows["measured"].copy(),
            clean=rows["clean"].copy(),
            fault=[FAULTS[int(f)] for f in rows["fault"]],
            severity_pct=rows["severity_pct"].copy(),
            redraws=int(sampler.redraws),
            model=self.model,
        )

    def fleet(
        self,
        first: int,
        stop: int,
        flights: int,
        seed: int = 0,
        noise: bool = True,
        **settings: object,
    ) -> dict[str, npt.NDArray[np.generic]]:
        """The rows of engines [first, stop) of a fleet flown for ``flights``
        flights each, as ``engine_sim fleet --first-engine FIRST --engines
        STOP-FIRST --flights F --seed S --engine MODEL`` writes them: {column:
        array} in FLEET_COLUMNS order, the same names and values (strings as
        arrays of str), engine-major, then flight, take-off before cruise.
        ``settings`` are engine_fleet_config's other fields (``fleet_config``).
        An engine's rows depend on (seed, engine) alone: partitions of a fleet
        may be generated in any order and concatenated."""
        cfg = fleet_config(flights, seed, noise, **settings)
        if not 0 <= first <= stop:
            raise ValueError(f"engines [{first}, {stop}): need 0 <= first <= stop")
        per = flights * len(PHASES)
        rows = np.zeros((stop - first) * per, dtype=FLEET_SAMPLE_DTYPE)
        done = C.c_longlong(0)
        for e in range(first, stop):  # one engine a call: a failure names its engine
            at = (e - first) * per
            status = self._lib.engine_fleet_fill(
                C.byref(self._eng), C.byref(cfg), e, 1, rows[at:].ctypes.data, C.byref(done)
            )
            _check(status, f"fleet engine {e}, row {done.value + 1}")
        return _fleet_columns(rows)

    def signatures(
        self, phase: str, severity_pct: float, n: int = 100, seed: int = 1
    ) -> dict[str, dict[str, float]]:
        """Fault signature matrix: {fault: {sensor column: mean % change}} over
        this model's envelope (``engine_sim signatures --engine MODEL``)."""
        out = np.zeros((N_FAULTS - 1, N_SENSORS), dtype=np.float64)
        status = self._lib.engine_signatures(
            C.byref(self._eng),
            _index(phase, PHASES, "phase"),
            severity_pct,
            n,
            seed,
            out.ctypes.data,
        )
        _check(status, f"signatures(phase={phase}, severity={severity_pct})")
        return {
            FAULTS[f + 1]: {col: float(out[f, i]) for i, col in enumerate(SENSOR_COLUMNS)}
            for f in range(N_FAULTS - 1)
        }
