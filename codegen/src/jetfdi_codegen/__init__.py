"""jetfdi codegen: a model bundle (JSON) to C99 for libfdi and golden vectors.

Reached as ``jetfdi codegen --bundle bundle.json --out-dir DIR``. It reads the
bundle only through ``jetfdi.bundle`` (validated, content hash checked) and
writes ``fdi_model.h``, ``fdi_model.c`` and ``fdi_golden.h``.
"""

__version__ = "0.1.0"

# The generated-code interface this generator writes; libfdi's fdi_types.h
# FDI_INTERFACE_VERSION must equal it (checked by the C compiler).
# 2: one table per method (fdi_egt_models, fdi_fault_tree) under fdi_phase_model.
# 3: FDI_MAX_DETECTION_WINDOW (the rings) and FDI_MAX_ISOLATION_WINDOW instead of
#    FDI_MAX_WINDOW (both); fdi_result.variant_alarm (was alarms).
# 4: fdi_phase_model names its methods (.detection, .isolation) and points at
#    every method's table (NULL: not the phase's); detection residual_vector
#    (fdi_residual_vector; FDI_MAX_SENSORS, FDI_MAX_RV_WINDOW, FDI_MAX_RV_INPUTS,
#    FDI_MAX_RV_TERMS; fdi_result.contributions).
# 5: residual_vector's standard-day correction (fdi_residual_vector.divisor,
#    fdi_standard_day, FDI_USES_STANDARD_DAY; regime bounds on the corrected fuel flow).
# 6: isolation method signatures (fdi_signatures, FDI_MAX_SIG_SUMS,
#    FDI_USES_FAULT_TREE, FDI_USES_SIGNATURES; fdi_result.severity, margin, unknown, group).
# 7: signatures' alternatives and confirmation (fdi_signatures.bias_coef,
#    n_input_biases, confirm_floor, alternative_share; fdi_result.unknown a reason).
# 8: fdi_signatures.unknown_share and .alternative_share per signature (arrays).
# 9: fdi_residual_vector.scan (the scan statistic over the last 1..window snapshots).
# 10: FDI_USES_RV_SCAN, FDI_USES_RV_WINDOW_SUM, FDI_USES_RV_MEASURED, FDI_USES_RV_CORRECTED
#    (which of residual_vector's statistics and inputs the phases use); the
#    residual_vector ring a row per snapshot (not part of the generated code).
# 11: residual_vector's tracker (fdi_residual_vector.learn, .gain, FDI_USES_TRACKER;
#    fdi_relearn, fdi_baseline; fdi_result.learning) and a persistent sensor bias
#    named (fdi_signatures.bias_field, FDI_SIG_PERSISTENCE, FDI_MAX_SIG_SUMS + 1
#    for |u|^2; fdi_result.sensor): issue 29.
# 12: a sensor declared failed (fdi_sensor_out; fdi_residual_vector.out_threshold,
#    fdi_residual_vector_baseline.out)
INTERFACE_VERSION = 12
