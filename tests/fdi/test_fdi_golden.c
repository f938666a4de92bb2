/* test_fdi_golden.c - libfdi on the host against the golden vectors of the
 * generated model (built twice by make: float and -DFDI_DOUBLE). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fdi.h"
#include "golden_check.h"

static void test_golden_parity(void **unused)
{
    golden_report rep;
    (void)unused;
    golden_check(&rep);
    printf("golden (%s): %lu rows, %lu compared, %lu of %lu values exact, worst %.3g of tolerance,"
           " %lu near-threshold differences (%lu rows skipped), %lu failures\n",
           sizeof(fdi_real) == 4 ? "float" : "double", (unsigned long)rep.rows,
           (unsigned long)rep.compared, (unsigned long)rep.exact, (unsigned long)rep.values,
           rep.worst, (unsigned long)rep.near_diffs, (unsigned long)rep.skipped,
           (unsigned long)rep.failures);
    assert_int_equal(rep.failures, 0);
    assert_true(rep.compared > rep.rows / 2u);
}

static void test_null_arguments(void **unused)
{
    fdi_state st;
    fdi_snapshot snap;
    fdi_result res;
    (void)unused;
    memset(&snap, 0, sizeof snap);
    assert_int_equal(fdi_init(NULL), FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_init(&st), FDI_OK);
    assert_int_equal(fdi_step(NULL, &snap, &res), FDI_BAD_ARGUMENT);
    assert_int_equal(res.status, FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_step(&st, NULL, &res), FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_step(&st, &snap, NULL), FDI_BAD_ARGUMENT);
}

static void test_unknown_phase_changes_nothing(void **unused)
{
    fdi_state st, before;
    fdi_snapshot snap;
    fdi_result res;
    const int32_t phases[] = {-1, FDI_N_PHASE_IDS, 1000, INT32_MIN};
    size_t k;
    (void)unused;
    memset(&snap, 0, sizeof snap);
    fdi_init(&st);
    before = st;
    for (k = 0; k < sizeof phases / sizeof phases[0]; ++k) {
        snap.phase = phases[k];
        assert_int_equal(fdi_step(&st, &snap, &res), FDI_UNKNOWN_PHASE);
        assert_int_equal(res.regime, -1);
        assert_memory_equal(&st, &before, sizeof st);
    }
}

/* The state's limit in float (double: twice), 1 KiB unless the build says
 * otherwise (a bundle whose phases use both detection methods holds both
 * methods' states in each phase). */
#ifndef FDI_STATE_LIMIT
#define FDI_STATE_LIMIT 1024u
#endif

static void test_state_size(void **unused)
{
    (void)unused;
    printf("fdi_state: %lu bytes (", (unsigned long)FDI_STATE_BYTES);
#if FDI_USES_EGT_MODELS
    printf("egt_models: window %d, %d variants; ", FDI_MAX_DETECTION_WINDOW, FDI_MAX_VARIANTS);
#endif
#if FDI_USES_RESIDUAL_VECTOR
    printf("residual_vector: window %d, %d sensors; ", FDI_MAX_RV_WINDOW, FDI_MAX_SENSORS);
#endif
    printf("%d nodes)\n", FDI_MAX_NODES);
    assert_true(FDI_STATE_BYTES <= FDI_STATE_LIMIT * (sizeof(fdi_real) / 4u));
}

/* The model's identity is the bundle's: fdi_model_hash() is the
 * content_sha256 the bundle file records (FDI_EXPECTED_HASH, read from the
 * JSON by the build, not by codegen), 64 lowercase hex digits, and
 * FDI_MODEL_HASH32 (which fdi_model.c checks its header against) is its
 * first 8. */
#ifndef FDI_EXPECTED_HASH
#error "build with -DFDI_EXPECTED_HASH='\"<the bundle's content_sha256>\"'"
#endif
static void test_model_hash_is_the_bundles(void **unused)
{
    const char *h = fdi_model_hash();
    char first[9];
    size_t i;
    (void)unused;
    assert_non_null(h);
    assert_int_equal(strlen(h), 64);
    for (i = 0; i < 64u; ++i) {
        assert_non_null(strchr("0123456789abcdef", h[i]));
    }
    assert_string_equal(h, FDI_EXPECTED_HASH);
    memcpy(first, h, 8);
    first[8] = '\0';
    assert_true(strtoul(first, NULL, 16) == (unsigned long)FDI_MODEL_HASH32);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden_parity),
        cmocka_unit_test(test_null_arguments),
        cmocka_unit_test(test_unknown_phase_changes_nothing),
        cmocka_unit_test(test_state_size),
        cmocka_unit_test(test_model_hash_is_the_bundles),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
