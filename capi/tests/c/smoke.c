/* The header used from C: build laws from TOML, evaluate contacts one by one and in a batch,
 * check the forces against the equations and the errors against the schema. Compiled and run
 * by capi/tests/c.rs; exits 0 on success, prints what failed otherwise. */
#include "sinterdem.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond)                                                        \
    do {                                                                   \
        if (!(cond)) {                                                     \
            fprintf(stderr, "smoke.c:%d: CHECK(%s) failed; last error: %s\n", \
                    __LINE__, #cond, sinterdem_last_error());              \
            failures++;                                                    \
        }                                                                  \
    } while (0)

static int close_to(double a, double b) { return fabs(a - b) <= 1e-12 * fabs(b); }

/* gran/hooke's normal physics: k_n u + m* gamma_n v, no tension. */
static void kelvin_voigt(void) {
    const char *text =
        "[law]\n"
        "kind = \"kelvin-voigt\"\n"
        "[law.kelvin_voigt]\n"
        "stiffness = 1e4\n"
        "damping_rate = 2e4\n";
    sinterdem_law *law = NULL;
    CHECK(sinterdem_law_new(text, &law) == SINTERDEM_OK);
    if (law == NULL) return;
    CHECK(strcmp(sinterdem_law_kind(law), "kelvin-voigt") == 0);
    size_t n = 99;
    CHECK(sinterdem_law_state_size(law, &n) == SINTERDEM_OK && n == 0);
    CHECK(sinterdem_law_prepare(law, 1e-6, 0.0, 293.15) == SINTERDEM_OK);

    const double u = 1e-6, v = 0.01, r = 1e-3, m = 1.0471975512e-5;
    sinterdem_force f;
    CHECK(sinterdem_law_evaluate(law, u, v, r, r, m, m, NULL, 0, &f) == SINTERDEM_OK);
    const double c = 0.5 * m * 2e4;
    CHECK(close_to(f.total, 1e4 * u + c * v));
    CHECK(close_to(f.elastic, 1e4 * u) && close_to(f.damping, c * v));
    CHECK(close_to(f.damping_coefficient, c) && f.stiffness == 1e4);
    CHECK(isinf(f.relaxation_time) && f.neck_radius == 0.0);
    CHECK(f.critical_step > 0.0 && f.critical_step < 2.0 / sqrt(1e4 / (0.5 * m)));
    double total = 0.0;
    CHECK(sinterdem_law_evaluate_force(law, u, v, r, r, m, m, NULL, 0, &total) == SINTERDEM_OK);
    CHECK(total == f.total);

    /* A batch: approaching, separating fast (clipped to 0), out of contact, a wall. */
    double overlap[4] = {u, u, -1e-7, u};
    double velocity[4] = {v, -1.0, v, v};
    double ri[4] = {r, r, r, r}, rj[4] = {r, r, r, INFINITY};
    double mi[4] = {m, m, m, m}, mj[4] = {m, m, m, INFINITY};
    double force[4];
    CHECK(sinterdem_law_evaluate_batch(law, 4, overlap, velocity, ri, rj, mi, mj, NULL, 0, force,
                                       NULL) == SINTERDEM_OK);
    CHECK(force[0] == f.total && force[1] == 0.0 && force[2] == 0.0);
    CHECK(close_to(force[3], 1e4 * u + m * 2e4 * v));
    sinterdem_law_free(law);
}

/* A sintering contact: a state of two doubles, the driving force, the neck. */
static void sintering(void) {
    const char *text =
        "[law]\n"
        "kind = \"sintering\"\n"
        "[law.sintering]\n"
        "time_scale = 1e10\n"
        "[process]\n"
        "temperature = [[0.0, 1273.0], [100.0, 1673.0]]\n";
    sinterdem_law *law = NULL;
    CHECK(sinterdem_law_new(text, &law) == SINTERDEM_OK);
    if (law == NULL) return;
    size_t n = 0;
    CHECK(sinterdem_law_state_size(law, &n) == SINTERDEM_OK && n == 2);
    double t = 0.0;
    CHECK(sinterdem_law_temperature_at(law, 50.0, &t) == SINTERDEM_OK && t == 1473.0);

    double state[2] = {0.0, 0.0};
    const double r = 1e-5, m = 2.47e-11, v = 1e-7;
    double u = 1e-8;
    sinterdem_force f;
    for (int step = 1; step <= 10; step++) {
        u += v * 1e-3;
        CHECK(sinterdem_law_prepare_scheduled(law, 1e-3, step * 1e-3) == SINTERDEM_OK);
        CHECK(sinterdem_law_evaluate(law, u, v, r, r, m, m, state, 2, &f) == SINTERDEM_OK);
    }
    CHECK(f.driving > 0.0 && state[0] != 0.0);
    CHECK(close_to(f.total, f.elastic + f.viscous + f.damping - f.driving));
    CHECK(close_to(f.neck_radius, sqrt(4.0 * 0.5 * r * u))); /* Coble: a^2 = 4 R* u */
    CHECK(isfinite(f.relaxation_time) && f.viscous_displacement == state[1]);

    /* Errors: a short state, a NULL output, a bad step; nothing changed by them. */
    double kept[2] = {state[0], state[1]};
    CHECK(sinterdem_law_evaluate(law, u, v, r, r, m, m, state, 1, &f) ==
          SINTERDEM_ERROR_STATE_SIZE);
    CHECK(strstr(sinterdem_last_error(), "state_len = 1") != NULL);
    CHECK(sinterdem_law_evaluate(law, u, v, r, r, m, m, state, 2, NULL) == SINTERDEM_ERROR_NULL);
    CHECK(sinterdem_law_prepare(law, -1.0, 0.0, 1673.0) == SINTERDEM_ERROR_ARGUMENT);
    CHECK(strcmp(sinterdem_last_error(), "dt = -1 is out of range: expected a finite value > 0 s") == 0);
    CHECK(state[0] == kept[0] && state[1] == kept[1]);
    sinterdem_law_free(law);
}

static void errors(void) {
    sinterdem_law *law = (sinterdem_law *)&failures; /* overwritten with NULL on failure */
    const char *both =
        "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\ndamping_ratio = 0.2\ndamping_rate = 2e4\n";
    CHECK(sinterdem_law_new(both, &law) == SINTERDEM_ERROR_SPEC && law == NULL);
    CHECK(strcmp(sinterdem_last_error(),
                 "[law.kelvin_voigt] damping_ratio = 0.2 and damping_rate = 20000 are both given: "
                 "give one of them") == 0);
    CHECK(sinterdem_law_new("[law]\nkind = \"hertz\"\n", &law) == SINTERDEM_ERROR_TOML);
    CHECK(strstr(sinterdem_last_error(), "hertz") != NULL);
    CHECK(sinterdem_law_new(NULL, &law) == SINTERDEM_ERROR_NULL);
    CHECK(strcmp(sinterdem_status_name(SINTERDEM_ERROR_NULL), "null pointer") == 0);
    sinterdem_law_free(NULL);
}

int main(void) {
    CHECK(sinterdem_abi_version() == SINTERDEM_ABI_VERSION);
    CHECK(sizeof(sinterdem_force) == 14 * sizeof(double));
    kelvin_voigt();
    sintering();
    errors();
    if (failures == 0) printf("smoke.c: ok\n");
    return failures == 0 ? 0 : 1;
}
