/* Pair style sinterdem: the contact laws of the Rust crate `sinterdem` (Kelvin-Voigt, Maxwell,
   sintering, blend) through its C ABI (capi/include/sinterdem.h), normal force only.

   pair_style sinterdem FILE.toml [temperature VALUE|v_name]
   pair_coeff * *

   The law is the [law] table of FILE.toml (the scene schema), with an optional [process]
   temperature. Per-contact states live in LAMMPS's neighbour history (fix NEIGH_HISTORY), so
   they follow atoms across ranks, reneighbouring and restart files. */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(sinterdem,PairSinterdem);
// clang-format on
#else

#ifndef LMP_PAIR_SINTERDEM_H
#define LMP_PAIR_SINTERDEM_H

#include "pair.h"

#include <string>
#include <vector>

struct sinterdem_law;

namespace LAMMPS_NS {

class PairSinterdem : public Pair {
 public:
  PairSinterdem(class LAMMPS *);
  ~PairSinterdem() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void transfer_history(double *, double *) override;
  double memory_usage() override;
  double atom2cut(int) override;
  double radii2cut(double, double) override;

 protected:
  std::string law_text;       // the whole law file, kept for restart files
  std::string law_source;     // where it came from, for messages
  std::string temp_variable;  // name of an equal-style variable for T, empty if none
  double temp_value;          // constant temperature from pair_style, NaN if none
  sinterdem_law *law;
  int size_history;           // doubles per contact in the history: the law's state + 2
  size_t law_state;           // the law's state doubles
  int history;
  int freeze_group_bit;
  int neighprev;
  double *onerad, *maxrad;
  class FixDummy *fix_dummy;
  class FixNeighHistory *fix_history;

  void allocate();
  void build_law();
  void prepare_step();
  double simulation_time();
  double temperature_now();
  [[noreturn]] void law_error(const char *what, int status);
  void apply(int i, int j, double fpair, double delx, double dely, double delz, int nlocal,
             int newton_pair);

  // The touching pairs of one compute(), as the C ABI's batch call takes them (kept between
  // steps: after the first steps nothing is allocated).
  struct Batch {
    std::vector<int> i, j;
    std::vector<double> delx, dely, delz, rinv, overlap, rate, radius_i, radius_j, mass_i, mass_j,
        force, state;
    std::vector<double *> slot;
    void reserve(size_t most, size_t state_len);
  } batch;
};

}    // namespace LAMMPS_NS

#endif
#endif
