/* ISA atmosphere and gas properties against reference values and their own
 * derivatives. */
#include "engine.h"
#include "test_util.h"

static void isa_reference_values(void **state) {
    (void)state;
    double T, P;
    assert_int_equal(engine_isa(0.0, &T, &P), ENGINE_OK);
    assert_rel(T, 288.15, 1e-12);
    assert_rel(P, 101325.0, 1e-12);
    /* ICAO standard atmosphere tables */
    assert_int_equal(engine_isa(11000.0, &T, &P), ENGINE_OK);
    assert_rel(T, 216.65, 1e-12);
    assert_rel(P, 22632.06, 2e-5);
    assert_int_equal(engine_isa(5000.0, &T, &P), ENGINE_OK);
    assert_rel(T, 255.65, 1e-12);
    assert_rel(P, 54019.9, 2e-5);
    assert_int_equal(engine_isa(15000.0, &T, &P), ENGINE_OK);
    assert_rel(T, 216.65, 1e-12);
    assert_rel(P, 12044.6, 2e-5);
    assert_int_equal(engine_isa(20000.0, &T, &P), ENGINE_OK);
    assert_rel(P, 5474.89, 2e-5);
    assert_int_equal(engine_isa(32000.0, &T, &P), ENGINE_OK);
    assert_rel(T, 228.65, 1e-12);
    assert_rel(P, 868.02, 1e-4);
}

static void isa_rejects_bad_altitude(void **state) {
    (void)state;
    double T = -1, P = -1;
    assert_int_equal(engine_isa(40000.0, &T, &P), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_isa(NAN, &T, &P), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_isa(-5000.0, &T, &P), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_isa(0.0, NULL, &P), ENGINE_ERR_NULL);
}

static void isa_is_continuous_at_layer_boundaries(void **state) {
    (void)state;
    const double h[] = {11000.0, 20000.0};
    for (int i = 0; i < 2; ++i) {
        double T1, P1, T2, P2;
        engine_isa(h[i] - 1e-6, &T1, &P1);
        engine_isa(h[i] + 1e-6, &T2, &P2);
        assert_rel(T1, T2, 1e-9);
        assert_rel(P1, P2, 1e-9);
    }
}

static void cp_reference_values(void **state) {
    (void)state;
    /* dry air, NIST/JANAF-based tables: 1005 J/kg/K at 300 K, 1142 at 1000 K */
    assert_rel(engine_gas_cp(300.0, 0.0), 1005.0, 3e-3);
    assert_rel(engine_gas_cp(1000.0, 0.0), 1142.0, 3e-3);
    /* combustion products carry more heat capacity than air */
    assert_true(engine_gas_cp(1500.0, 0.03) > engine_gas_cp(1500.0, 0.0) * 1.03);
    const double cp = engine_gas_cp(300.0, 0.0);
    assert_rel(cp / (cp - ENGINE_GAS_R), 1.4, 2e-3);
}

static void enthalpy_zero_at_reference(void **state) {
    (void)state;
    assert_true(fabs(engine_gas_h(298.15, 0.0)) < 1e-9);
    assert_true(fabs(engine_gas_h(298.15, 0.03)) < 1e-9);
}

/* h and phi are the exact antiderivatives of cp and cp/T: central differences agree. */
static void enthalpy_and_entropy_derivatives(void **state) {
    (void)state;
    const double fars[] = {0.0, 0.015, 0.03};
    for (int f = 0; f < 3; ++f) {
        for (double T = 220.0; T <= 2100.0; T += 47.0) {
            const double d = 1e-3;
            const double dh = (engine_gas_h(T + d, fars[f]) - engine_gas_h(T - d, fars[f])) / (2 * d);
            const double dphi =
                (engine_gas_phi(T + d, fars[f]) - engine_gas_phi(T - d, fars[f])) / (2 * d);
            assert_rel(dh, engine_gas_cp(T, fars[f]), 1e-7);
            assert_rel(dphi, engine_gas_cp(T, fars[f]) / T, 1e-7);
        }
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(isa_reference_values),
        cmocka_unit_test(isa_rejects_bad_altitude),
        cmocka_unit_test(isa_is_continuous_at_layer_boundaries),
        cmocka_unit_test(cp_reference_values),
        cmocka_unit_test(enthalpy_zero_at_reference),
        cmocka_unit_test(enthalpy_and_entropy_derivatives),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
