/*
 * sinterdem.h: the C ABI of the sinterdem contact laws (Kelvin-Voigt, Maxwell, sintering,
 * blend), for a host code (LAMMPS, LIGGGHTS, MercuryDPM, your own) that keeps the particles,
 * the neighbour lists and the per-contact history, and asks the library for the normal force
 * of each contact.
 *
 * Link with libsinterdem_capi.a (plus -lpthread -ldl -lm) or libsinterdem_capi.so, built by
 * `cargo build --release -p sinterdem-capi` (target/release/). docs/capi.md has the whole
 * story; every function is documented here too.
 *
 * Units are SI. Forces are compression-positive: apply +force along n to particle j and
 * -force along n to particle i, n the unit normal from i to j. The overlap is
 * u = r_i + r_j - |x_j - x_i| (> 0 in contact) and the normal velocity v = du/dt (> 0 while
 * the particles approach). A plane wall is particle j with radius_j = mass_j = INFINITY.
 *
 * Errors: every function that can fail returns a sinterdem_status; on anything but
 * SINTERDEM_OK, sinterdem_last_error() gives a message a host can print. No Rust panic crosses
 * this boundary (a panic becomes SINTERDEM_ERROR_PANIC). Every pointer argument is checked for
 * NULL (SINTERDEM_ERROR_NULL) unless documented as optional. Nothing is allocated by the
 * evaluate calls.
 *
 * Thread safety: a sinterdem_law is read-only in the evaluate calls, so any number of threads
 * may evaluate contacts with the same law at once (each on its own state doubles).
 * sinterdem_law_prepare* and sinterdem_law_free change the law: call them when no other thread
 * uses that law (between the host's force loops). sinterdem_law_clone gives a thread its own
 * law to prepare independently. The error message is per thread.
 *
 * Stability: this header only grows (new functions, new status codes at the end). A change to
 * an existing declaration bumps SINTERDEM_ABI_VERSION; compare it with sinterdem_abi_version()
 * at start-up.
 */
#ifndef SINTERDEM_H
#define SINTERDEM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The version of the ABI this header describes: sinterdem_abi_version() of a matching
 * library returns the same number. */
#define SINTERDEM_ABI_VERSION 1

/* What a call did. */
typedef enum sinterdem_status {
    /* Success. */
    SINTERDEM_OK = 0,
    /* A required pointer argument was NULL. */
    SINTERDEM_ERROR_NULL = 1,
    /* The law text is not UTF-8, not TOML, or does not fit the schema (an unknown key, a
     * wrong type, a missing [law] table): the message is the TOML reader's. */
    SINTERDEM_ERROR_TOML = 2,
    /* A key's value is out of range, a required key is missing or a table is not used by the
     * kind: the message names the key path, the value and the valid range (as for a scene). */
    SINTERDEM_ERROR_SPEC = 3,
    /* A number argument is out of range (dt, time, temperature, a radius, a mass, an overlap
     * or velocity that is not finite): the message names it, its value and the range. */
    SINTERDEM_ERROR_ARGUMENT = 4,
    /* The state doubles given are fewer than sinterdem_law_state_size(). */
    SINTERDEM_ERROR_STATE_SIZE = 5,
    /* An evaluate call before the first sinterdem_law_prepare*. */
    SINTERDEM_ERROR_NOT_PREPARED = 6,
    /* A file could not be read (sinterdem_law_from_file). */
    SINTERDEM_ERROR_IO = 7,
    /* A bug in the library: a Rust panic was caught at the boundary. The law handle involved
     * may be in an unspecified (but memory-safe) state; free it. */
    SINTERDEM_ERROR_PANIC = 8
} sinterdem_status;

/* An immutable-between-prepares contact law with its step data: opaque. */
typedef struct sinterdem_law sinterdem_law;

/* The normal force of one contact at the end of the step, decomposed, with what a host's
 * step control, output and energy accounting read. total = elastic + viscous + damping -
 * driving. Out of contact (overlap <= 0) every part is 0, relaxation_time and critical_step
 * are INFINITY. */
typedef struct sinterdem_force {
    /* The force on the particles, N (compression-positive). */
    double total;
    /* Spring in parallel (Kelvin-Voigt k_n u), N. */
    double elastic;
    /* Force through the Maxwell branch F_M (spring and dashpot in series), N. */
    double viscous;
    /* Dashpot on a rate (Kelvin-Voigt c_n v, after the no-tension clip; the Maxwell
     * elastic-rate dashpot), N. */
    double damping;
    /* Sintering driving force F_s >= 0 (attractive, subtracted from the total), N. */
    double driving;
    /* Tangent stiffness dF/du of the elastic parts, N/m. */
    double stiffness;
    /* Dashpot coefficient dF/dv, N s/m. */
    double damping_coefficient;
    /* Relaxation time eta/k_n of a Maxwell branch, s; INFINITY without one. */
    double relaxation_time;
    /* Largest stable time step of velocity Verlet (LAMMPS's fix nve/sphere) on this contact
     * alone, s, without a safety factor: the oscillator limit on stiffness, damping and
     * effective mass, the rate-form spring limit of a Maxwell branch, and the law's own
     * state-update limit (2 tau for a forward-Euler branch). INFINITY if there is none. */
    double critical_step;
    /* Neck radius of a sintering contact, m (0 for laws without a neck). */
    double neck_radius;
    /* Accumulated viscous displacement u_v of a Maxwell branch (the contact's shrinkage), m. */
    double viscous_displacement;
    /* Energy stored in the contact's springs, J (the contact's potential energy). */
    double stored_energy;
    /* Power dissipated in the contact's dashpots over the step, W. */
    double dissipation;
    /* Energy dissipated over the step that is not a rate (plastic work), J; 0 for these laws. */
    double dissipated_work;
} sinterdem_force;

/* SINTERDEM_ABI_VERSION of the library linked. */
uint32_t sinterdem_abi_version(void);

/* The message of the last call on this thread that did not return SINTERDEM_OK, as a
 * NUL-terminated UTF-8 string ("" if there was none). Successful calls leave it alone. The
 * pointer stays valid until the next failing call on this thread; copy it to keep it. Never
 * NULL. */
const char *sinterdem_last_error(void);

/* A static name for a status ("ok", "null pointer", ...); "unknown status" for a value that is
 * not one. Never NULL. */
const char *sinterdem_status_name(sinterdem_status status);

/* Builds a law from TOML text (NUL-terminated, UTF-8): a document with a [law] table in the
 * scene schema of docs/scenes.md (kind and the [law.kelvin_voigt], [law.maxwell],
 * [law.sintering], [law.blend] tables; same keys, checks and messages) and optionally a
 * [process] table with the one key temperature (K: a number, or a table [[t, T], ...] against
 * the host's simulation time in s). Any other table or key is an error. On success *out holds
 * a new law (free it with sinterdem_law_free); on failure *out is NULL. */
sinterdem_status sinterdem_law_new(const char *toml_text, sinterdem_law **out);

/* sinterdem_law_new on the contents of the file at path (NUL-terminated); the error message
 * starts with "<path>: ". */
sinterdem_status sinterdem_law_from_file(const char *path, sinterdem_law **out);

/* A copy of law, prepared as law is (for a thread of its own). *out is NULL on failure. */
sinterdem_status sinterdem_law_clone(const sinterdem_law *law, sinterdem_law **out);

/* Frees a law from sinterdem_law_new, _from_file or _clone. NULL is a no-op. */
void sinterdem_law_free(sinterdem_law *law);

/* The law's kind as the file spells it: "kelvin-voigt", "maxwell", "sintering" or "blend"
 * (static storage); NULL for a NULL law. */
const char *sinterdem_law_kind(const sinterdem_law *law);

/* The number of doubles of one contact's state (0 for Kelvin-Voigt, 2 for Maxwell and
 * sintering, 3 for a blend). The host keeps that many doubles per contact (a LAMMPS
 * neighbour-history slot); all zeros is a fresh contact: set them to 0 when a contact starts
 * and when it ends. */
sinterdem_status sinterdem_law_state_size(const sinterdem_law *law, size_t *out);

/* Whether the law text had a [process] temperature: *out = 1 if so, 0 if not. */
sinterdem_status sinterdem_law_has_temperature(const sinterdem_law *law, int *out);

/* The temperature the law's [process] temperature gives at time (s), K, in *out; without one,
 * the scenes' default, 293.15 K. */
sinterdem_status sinterdem_law_temperature_at(const sinterdem_law *law, double time,
                                              double *out);

/* Once per step, before that step's evaluate calls: the step dt (s, finite, > 0), the host's
 * simulation time (s, finite; what the blend's time ramp and the [process] temperature table
 * read; the bundled solver passes the time at the start of the step it takes) and the
 * temperature (K, finite, > 0). Precomputes what depends on the step only (the sintering
 * law's Arrhenius diffusivity). On failure the law keeps its previous preparation. */
sinterdem_status sinterdem_law_prepare(sinterdem_law *law, double dt, double time,
                                       double temperature);

/* sinterdem_law_prepare at the temperature sinterdem_law_temperature_at(law, time) gives. */
sinterdem_status sinterdem_law_prepare_scheduled(sinterdem_law *law, double dt, double time);

/* Advances one contact over the prepared step and writes its force at the end of the step to
 * *out. overlap (m) and normal_velocity (m/s) finite; radius_i (m) and mass_i (kg) finite
 * and > 0; radius_j and mass_j > 0, INFINITY for a wall. state: state_len doubles, at least
 * sinterdem_law_state_size() (it may be NULL when that is 0), read and written in place.
 * Out of contact (overlap <= 0) the force is zero and the state is left as it is. On failure
 * the state and *out are unchanged. */
sinterdem_status sinterdem_law_evaluate(const sinterdem_law *law, double overlap,
                                        double normal_velocity, double radius_i,
                                        double radius_j, double mass_i, double mass_j,
                                        double *state, size_t state_len, sinterdem_force *out);

/* sinterdem_law_evaluate writing only the total force (N) to *force: the cheapest call for a
 * host's pair loop (no critical step, neck or energy computed). */
sinterdem_status sinterdem_law_evaluate_force(const sinterdem_law *law, double overlap,
                                              double normal_velocity, double radius_i,
                                              double radius_j, double mass_i, double mass_j,
                                              double *state, size_t state_len, double *force);

/* sinterdem_law_evaluate over count contacts given as arrays (structure of arrays), contact c
 * reading overlap[c], normal_velocity[c], radius_i[c], radius_j[c], mass_i[c], mass_j[c] and
 * its state at state + c * state_stride (state_stride >= sinterdem_law_state_size(); state may
 * be NULL when that is 0; a stride larger than the state size leaves the host room for its own
 * doubles after each state). Writes force[c] (the total) and, if detail is not NULL,
 * detail[c] (all the parts). count = 0 does nothing. The contacts are evaluated in order; on
 * a bad input the call stops at that contact (the message names its index), contacts before it
 * are evaluated, it and those after it are untouched. The outputs (state, force, detail) must
 * not overlap each other or the inputs. */
sinterdem_status sinterdem_law_evaluate_batch(const sinterdem_law *law, size_t count,
                                              const double *overlap,
                                              const double *normal_velocity,
                                              const double *radius_i, const double *radius_j,
                                              const double *mass_i, const double *mass_j,
                                              double *state, size_t state_stride,
                                              double *force, sinterdem_force *detail);

/* Starts the law on a contact that already carries `force` (N) from elsewhere (another law, a
 * restart from a code without these states), so the force is continuous: writes the state
 * that carries it and the force now to *out, without advancing time (the library's
 * ContactModel::activate). Arguments as for sinterdem_law_evaluate; the law must be prepared.
 * A law without a state (Kelvin-Voigt) gives its own force from the kinematics. */
sinterdem_status sinterdem_law_activate(const sinterdem_law *law, double overlap,
                                        double normal_velocity, double radius_i,
                                        double radius_j, double mass_i, double mass_j,
                                        double force, double *state, size_t state_len,
                                        sinterdem_force *out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SINTERDEM_H */
