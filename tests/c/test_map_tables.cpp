// Map tables in the cycle: an engine file whose compressor maps are tables
// written from the analytic maps (and whose turbines stay analytic) sizes to
// the reference's design exactly, since a table is scaled to its design
// coordinates, and flies the reference's operating points to within the
// tables' interpolation error. Through the files and keys a user writes.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "engine.h"
#include "maps.hpp"

extern "C" {
#include "test_util.h"
}

namespace {

// A compressor map file tabulating an analytic map on ns speed lines x nb betas
// (pressure ratio for a design ratio pr_d; efficiency for 0.9 at design: the
// table is scaled to the design anyway).
std::string tabulate(const eng::CompressorMapData& m, double pr_d, int ns, int nb) {
    std::string s = "99 tabulated analytic map\n";
    char buf[64];
    const char* blocks[3] = {"Mass Flow", "Efficiency", "Pressure Ratio"};
    for (int b = 0; b < 3; ++b) {
        s += blocks[b];
        std::snprintf(buf, sizeof buf, "\n %d.%03d", ns + 1, nb + 1);
        s += buf;
        for (int j = 0; j < nb; ++j) {
            std::snprintf(buf, sizeof buf, " %.17g", static_cast<double>(j) / (nb - 1));
            s += buf;
        }
        s += "\n";
        for (int i = 0; i < ns; ++i) {
            const double n = m.n_min + (m.n_max - m.n_min) * i / (ns - 1);
            std::snprintf(buf, sizeof buf, " %.17g", n);
            s += buf;
            for (int j = 0; j < nb; ++j) {
                const eng::CompressorMapPoint p =
                    eng::compressor_map_eval(m, n, static_cast<double>(j) / (nb - 1), pr_d, 0.9);
                std::snprintf(buf, sizeof buf, " %.17g", b == 0 ? p.wc_rel : b == 1 ? p.eff : p.pr);
                s += buf;
            }
            s += "\n";
        }
    }
    return s;
}

void write(const std::string& path, const std::string& text) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    assert_non_null(f);
    assert_int_equal(std::fwrite(text.data(), 1, text.size(), f), text.size());
    std::fclose(f);
}

// The reference's design and envelopes, as an engine file, plus extra keys.
const char* const kReference =
    "name = tabulated\n"
    "airflow_kgps = 530\nbypass_ratio = 5\nfan_pr = 1.65\nlpc_pr = 1.9\n"
    "hpc_pr = 8.9473684210526319\nt4_K = 1600\n"
    "eff_fan = 0.89\neff_lpc = 0.88\neff_hpc = 0.855\neff_hpt = 0.895\neff_lpt = 0.915\n"
    "n1_rpm = 3600\nn2_rpm = 10400\ninertia_lp_kgm2 = 300\ninertia_hp_kgm2 = 40\n"
    "takeoff = 0 1000 0.42 0.56 296.15 301.15 -30 35 1.6 2.0 0.35 1.0\n"
    "cruise = 3000 14000 0.55 0.95 229.15 307.15 -30 35 0.9 1.55 0.35 1.0\n";

}  // namespace

static void tables_of_the_analytic_maps_fly_the_reference(void** state) {
    (void)state;
    char dir[] = "/tmp/jetfdi_map_tables_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const std::string d = dir;
    // 41 x 40: the table's nodes are the analytic map's; cubic between them
    write(d + "/fan.map", tabulate(eng::kFanMap, 1.65, 40, 40));
    write(d + "/lpc.map", tabulate(eng::kLpcMap, 1.9, 40, 40));
    write(d + "/hpc.map", tabulate(eng::kHpcMap, 8.9473684210526319, 40, 40));
    std::string text = kReference;
    char keys[512];
    std::snprintf(keys, sizeof keys,
                  "fan_map = fan.map\nfan_map_design = 1 %.17g\n"
                  "lpc_map = lpc.map\nlpc_map_design = 1 %.17g\n"
                  "hpc_map = hpc.map\nhpc_map_design = 1 %.17g\n",
                  eng::kFanMap.beta_design, eng::kLpcMap.beta_design, eng::kHpcMap.beta_design);
    text += keys;
    const std::string where = d + "/tabulated.engine";  // map paths are relative to it
    engine tab, ref;
    char err[320];
    const engine_status s = engine_init_file(&tab, text.c_str(), where.c_str(), err, sizeof err);
    if (s != ENGINE_OK) print_error("%s\n", err);
    assert_int_equal(s, ENGINE_OK);
    assert_int_equal(engine_init(&ref), ENGINE_OK);
    // the design: the same scalars, areas and results
    assert_rel(tab.design.wc_fan, ref.design.wc_fan, 1e-12);
    assert_rel(tab.design.a_core_m2, ref.design.a_core_m2, 1e-12);
    assert_rel(tab.design.thrust_N, ref.design.thrust_N, 1e-12);
    assert_rel(tab.design.hpt_pr, ref.design.hpt_pr, 1e-12);
    // operating points over both envelopes, healthy and faulty
    double worst = 0.0;
    for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
        engine_rng rng;
        engine_rng_seed(&rng, 5u + static_cast<unsigned>(ph));
        for (int i = 0; i < 300; ++i) {
            engine_conditions c;
            engine_envelope_sample(&ref, static_cast<engine_phase>(ph), &rng, &c);
            engine_health h;
            std::memset(&h, 0, sizeof h);
            h.severity_pct[i % ENGINE_FAULT_COUNT] = (i % ENGINE_FAULT_COUNT) ? 3.0 : 0.0;
            engine_point a, b;
            assert_int_equal(engine_solve(&tab, &c, &h, &a), ENGINE_OK);
            assert_int_equal(engine_solve(&ref, &c, &h, &b), ENGINE_OK);
            const double* va = &a.sensors.wf_kgps;
            const double* vb = &b.sensors.wf_kgps;
            for (size_t k = 0; k < sizeof a.sensors / sizeof(double); ++k)
                worst = std::fmax(worst, std::fabs(va[k] / vb[k] - 1.0));
        }
    }
    std::printf("tabulated analytic compressor maps: largest sensor difference %.2g\n", worst);
    assert_true(worst < 1e-5);  // measured 2.3e-7
    for (const char* f : {"/fan.map", "/lpc.map", "/hpc.map"}) std::remove((d + f).c_str());
    std::remove(dir);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(tables_of_the_analytic_maps_fly_the_reference),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
