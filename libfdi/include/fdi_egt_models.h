/*
 * fdi_egt_models.h - detection method "egt_models" (the thesis's EGT
 * formulas; its code: libfdi/src/fdi_egt_models.c): its table, what codegen's
 * emit_egt_models writes for a phase (fdi_phase_model.egt_models), its part
 * of a phase's state (fdi_phase_state.egt_models), and what its steps hand
 * to the commit. fdi.h includes it; a firmware includes fdi.h.
 */
#ifndef FDI_EGT_MODELS_H
#define FDI_EGT_MODELS_H

#include "fdi_model.h"

/* Per variant and regime a model of EGT; z = (EGT - model) / scale, and a
 * variant alarms when the mean of z over its window exceeds its threshold. */
typedef struct {
    fdi_formula egt; /* model EGT of one variant in one regime */
    fdi_real scale;  /* residual scale (K): z = (EGT - model) / scale */
} fdi_regime_model;

typedef struct {
    uint8_t n_variants;
    const uint16_t *window;         /* per variant */
    const fdi_real *threshold;      /* per variant, on the window mean of z */
    const fdi_regime_model *models; /* [variant * n_regimes + regime] */
} fdi_egt_models;

#if FDI_USES_EGT_MODELS
/* Its part of a phase's state: per variant a ring of the last window scaled
 * residuals (head: where the next one goes; count: how many so far, up to
 * the window; fdi_window.h). */
typedef struct {
    fdi_real ring[FDI_MAX_VARIANTS][FDI_MAX_DETECTION_WINDOW];
    uint16_t head[FDI_MAX_VARIANTS];
    uint16_t count[FDI_MAX_VARIANTS];
} fdi_egt_models_state;

/* Inside libfdi: its operations (fdi_method.h, fdi.c's registry). */
extern const struct fdi_detection_ops fdi_egt_models_ops;
#endif

/* Inside libfdi: what steps 4-6 hand to the commit, each variant's scaled
 * residual z (a member of fdi_detection_pending, fdi_method.h). */
typedef struct {
    fdi_real z[FDI_MAX_VARIANTS];
} fdi_egt_models_pending;

#endif /* FDI_EGT_MODELS_H */
