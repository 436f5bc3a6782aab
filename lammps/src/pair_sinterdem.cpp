/* Pair style sinterdem: see pair_sinterdem.h and docs/lammps.md. */

#include "pair_sinterdem.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_dummy.h"
#include "fix_neigh_history.h"
#include "force.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"
#include "variable.h"

#include "sinterdem.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

using namespace LAMMPS_NS;

namespace {

// single() outputs, compute pair/local pN = svector[N-1]; docs/lammps.md lists them.
enum SingleExtra { S_FORCE, S_OVERLAP, S_NECK, S_VISCOUS, S_DRIVING, S_DAMPING, S_ELASTIC, S_COUNT };

const char *history_id_prefix = "NEIGH_HISTORY_SD";

// The library's message on one line, so that LAMMPS's ERROR: line holds all of it: a TOML
// parse error comes as a header, a source excerpt (lines of "N |" and "|") and the cause.
std::string one_line(const std::string &message)
{
  std::string out;
  std::istringstream lines(message);
  std::string line;
  while (std::getline(lines, line)) {
    size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos) continue;
    size_t bar = line.find_first_not_of("0123456789 ", start);
    if (bar != std::string::npos && line[bar] == '|') continue;
    if (!out.empty()) out += ": ";
    out += line.substr(start);
  }
  return out;
}

}    // namespace

PairSinterdem::PairSinterdem(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 1;
  restartinfo = 1;
  no_virial_fdotr_compute = 1;
  centroidstressflag = CENTROID_NOTAVAIL;
  finitecutflag = 1;
  single_extra = S_COUNT;
  svector = new double[S_COUNT];

  law = nullptr;
  temp_value = std::numeric_limits<double>::quiet_NaN();
  size_history = 0;
  law_state = 0;
  history = 0;
  freeze_group_bit = 0;
  neighprev = 0;
  onerad = maxrad = nullptr;

  // A state is a set of scalars (not a vector along the line of centres): the partner's copy
  // is the same numbers, not their negation.
  nondefault_history_transfer = 1;

  // The placeholder keeps the history fix at this point of the fix list (as the granular
  // styles do); init_style() replaces it once the state size is known.
  fix_history = nullptr;
  fix_dummy = dynamic_cast<FixDummy *>(
      modify->add_fix(std::string(history_id_prefix) + "_DUMMY" + std::to_string(instance_me) +
                      " all DUMMY"));
}

PairSinterdem::~PairSinterdem()
{
  delete[] svector;
  if (law) sinterdem_law_free(law);
  if (!fix_history)
    modify->delete_fix(std::string(history_id_prefix) + "_DUMMY" + std::to_string(instance_me));
  else
    modify->delete_fix(std::string(history_id_prefix) + std::to_string(instance_me));
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    delete[] onerad;
    delete[] maxrad;
  }
}

void PairSinterdem::allocate()
{
  allocated = 1;
  int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  onerad = new double[n + 1];
  maxrad = new double[n + 1];
}

/* ---------------------------------------------------------------------- */

[[noreturn]] void PairSinterdem::law_error(const char *what, int status)
{
  error->all(FLERR, "pair_style sinterdem: {}: {} ({})", what, one_line(sinterdem_last_error()),
             sinterdem_status_name(static_cast<sinterdem_status>(status)));
  throw 0;    // not reached: error->all() exits
}

void PairSinterdem::build_law()
{
  if (law) sinterdem_law_free(law);
  law = nullptr;
  if (sinterdem_abi_version() != SINTERDEM_ABI_VERSION)
    error->all(FLERR, "pair_style sinterdem: the sinterdem library has ABI version {}, this "
                      "style was built for {}: rebuild (bash lammps/build.sh)",
               sinterdem_abi_version(), SINTERDEM_ABI_VERSION);
  sinterdem_law *made = nullptr;
  int status = sinterdem_law_new(law_text.c_str(), &made);
  if (status != SINTERDEM_OK) law_error(law_source.c_str(), status);
  law = made;
  size_t n = 0;
  status = sinterdem_law_state_size(law, &n);
  if (status != SINTERDEM_OK) law_error(law_source.c_str(), status);
  law_state = n;
  // A law with a state keeps two more doubles per contact: its overlap and its force at the
  // last step.
  size_history = n > 0 ? static_cast<int>(n) + 2 : 0;
  history = size_history > 0;
  beyond_contact = 0;
}

void PairSinterdem::settings(int narg, char **arg)
{
  if (narg < 1)
    error->all(FLERR,
               "Illegal pair_style sinterdem command: expected FILE.toml "
               "[temperature VALUE|v_name], got no argument");
  std::string path = arg[0];
  temp_variable.clear();
  temp_value = std::numeric_limits<double>::quiet_NaN();
  for (int iarg = 1; iarg < narg; iarg += 2) {
    std::string key = arg[iarg];
    if (key != "temperature")
      error->all(FLERR,
                 "Illegal pair_style sinterdem command: unknown keyword '{}' (valid: temperature)",
                 key);
    if (iarg + 1 >= narg)
      error->all(FLERR,
                 "Illegal pair_style sinterdem command: temperature needs a value in K "
                 "(a finite number > 0) or v_name");
    std::string value = arg[iarg + 1];
    if (value.rfind("v_", 0) == 0) {
      temp_variable = value.substr(2);
    } else {
      char *end = nullptr;
      double t = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !std::isfinite(t) || t <= 0.0)
        error->all(FLERR,
                   "Illegal pair_style sinterdem command: temperature = '{}' is out of range: "
                   "expected a finite number > 0 K or v_name",
                   value);
      temp_value = t;
    }
  }

  // Rank 0 reads the file; every rank builds the same law from the same text.
  int len = 0;
  std::string text;
  if (comm->me == 0) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      len = -1;
    } else {
      std::ostringstream buf;
      buf << in.rdbuf();
      text = buf.str();
      len = static_cast<int>(text.size());
    }
  }
  MPI_Bcast(&len, 1, MPI_INT, 0, world);
  if (len < 0)
    error->all(FLERR, "pair_style sinterdem: cannot read the law file '{}': {}", path,
               utils::getsyserror());
  text.resize(len);
  MPI_Bcast(&text[0], len, MPI_CHAR, 0, world);
  law_text = text;
  law_source = path;
  int previous = fix_history ? size_history : -1;
  build_law();
  if (previous >= 0 && previous != size_history)
    error->all(FLERR,
               "pair_style sinterdem: {} needs {} history doubles per contact, the running "
               "law kept {}: a law with another state cannot replace it within a run (use "
               "pair_style none first)",
               path, size_history, previous);
}

void PairSinterdem::coeff(int narg, char **arg)
{
  if (narg != 2)
    error->all(FLERR, "Incorrect args for pair coefficients: pair_coeff * * (no parameters: the "
                      "law file holds them)");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

void PairSinterdem::init_style()
{
  if (!law) error->all(FLERR, "pair_style sinterdem: no law (pair_style sinterdem FILE.toml)");
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "pair_style sinterdem requires atom attributes radius, rmass "
                      "(atom_style sphere)");
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "pair_style sinterdem requires ghost atoms store velocity "
                      "(comm_modify vel yes)");
  if (!temp_variable.empty()) {
    int ivar = input->variable->find(temp_variable.c_str());
    if (ivar < 0)
      error->all(FLERR, "pair_style sinterdem: temperature variable '{}' does not exist",
                 temp_variable);
    if (!input->variable->equalstyle(ivar))
      error->all(FLERR, "pair_style sinterdem: temperature variable '{}' is not equal-style",
                 temp_variable);
  }

  int irequest = neighbor->request(this, instance_me);
  neighbor->requests[irequest]->size = 1;
  if (history) neighbor->requests[irequest]->history = 1;

  if (history && fix_history == nullptr) {
    auto cmd = fmt::format("{}{} all NEIGH_HISTORY {}", history_id_prefix, instance_me,
                           size_history);
    fix_history = dynamic_cast<FixNeighHistory *>(modify->replace_fix(
        std::string(history_id_prefix) + "_DUMMY" + std::to_string(instance_me), cmd, 1));
    fix_history->pair = this;
  }

  int ifreeze = modify->find_fix_by_style("^freeze");
  freeze_group_bit = ifreeze < 0 ? 0 : modify->fix[ifreeze]->groupbit;

  // The cutoff is the largest radius pair of each type pair, as for the granular styles.
  for (int i = 1; i <= atom->ntypes; i++) onerad[i] = 0.0;
  double *radius = atom->radius;
  int *type = atom->type;
  for (int i = 0; i < atom->nlocal; i++) onerad[type[i]] = MAX(onerad[type[i]], radius[i]);
  MPI_Allreduce(&onerad[1], &maxrad[1], atom->ntypes, MPI_DOUBLE, MPI_MAX, world);

  if (history) {
    int ifix = modify->find_fix(history_id_prefix + std::to_string(instance_me));
    if (ifix < 0) error->all(FLERR, "pair_style sinterdem: its fix NEIGH_HISTORY is missing");
    fix_history = dynamic_cast<FixNeighHistory *>(modify->fix[ifix]);
  }
}

double PairSinterdem::init_one(int i, int j)
{
  if (!allocated) allocate();
  return maxrad[i] + maxrad[j];
}

double PairSinterdem::atom2cut(int i) { return 2.0 * atom->radius[i]; }

double PairSinterdem::radii2cut(double r1, double r2) { return r1 + r2; }

void PairSinterdem::transfer_history(double *source, double *target)
{
  for (int k = 0; k < size_history; k++) target[k] = source[k];
}

/* ---------------------------------------------------------------------- */

double PairSinterdem::temperature_now()
{
  if (!temp_variable.empty()) {
    int ivar = input->variable->find(temp_variable.c_str());
    if (ivar < 0)
      error->all(FLERR, "pair_style sinterdem: temperature variable '{}' does not exist",
                 temp_variable);
    return input->variable->compute_equal(ivar);
  }
  return temp_value;
}

double PairSinterdem::simulation_time()
{
  return update->atime + (update->ntimestep - update->atimestep) * update->dt;
}

void PairSinterdem::prepare_step()
{
  double time = simulation_time();
  int status = std::isnan(temp_value) && temp_variable.empty()
      ? sinterdem_law_prepare_scheduled(law, update->dt, time)
      : sinterdem_law_prepare(law, update->dt, time, temperature_now());
  if (status != SINTERDEM_OK) law_error("prepare", status);
}

void PairSinterdem::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  prepare_step();

  // During setup the positions are those of the last step: the states already hold that
  // step, so they are not advanced twice.
  const bool advance = !update->setupflag;

  double **x = atom->x;
  double **v = atom->v;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  int **firsttouch = history ? fix_history->firstflag : nullptr;
  double **firststate = history ? fix_history->firstvalue : nullptr;

  // Pass 1 gathers the touching pairs into arrays, one batch call evaluates them all (the law
  // dispatched once, no per-contact parts computed), pass 2 applies the forces.
  size_t most = 0;
  for (int ii = 0; ii < inum; ii++) most += numneigh[ilist[ii]];
  batch.reserve(most, law_state);
  size_t n = 0;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double radi = radius[i];
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    int *touch = history ? firsttouch[i] : nullptr;
    double *states = history ? firststate[i] : nullptr;

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xi - x[j][0];
      const double dely = yi - x[j][1];
      const double delz = zi - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radj = radius[j];
      const double radsum = radi + radj;

      if (rsq >= radsum * radsum) {
        if (history) {
          touch[jj] = 0;
          double *slot = &states[size_history * jj];
          for (int k = 0; k < size_history; k++) slot[k] = 0.0;
        }
        continue;
      }
      // A frozen sphere does not move: the law takes it as particle j of infinite mass (the
      // effective mass is the other's); two frozen spheres do not interact.
      const bool frozen_i = mask[i] & freeze_group_bit, frozen_j = mask[j] & freeze_group_bit;
      if (frozen_i && frozen_j) continue;

      const double r = sqrt(rsq);
      const double rinv = 1.0 / r;
      const double overlap = radsum - r;
      double *slot = history ? &states[size_history * jj] : nullptr;
      if (history && !advance && touch[jj] && overlap == slot[law_state]) {
        // Setup at the positions of the step the state holds: that step's force, so a run
        // split in two (or continued from a restart file) is the same run.
        apply(i, j, slot[law_state + 1] * rinv, delx, dely, delz, nlocal, newton_pair);
        continue;
      }
      // Approach rate du/dt = -(v_i - v_j).(x_i - x_j)/r; for a contact that lasted the step,
      // the change of its overlap, so a box that a barostat or fix deform rescales loads the
      // rate-form laws too (LAMMPS's velocities do not hold that affine motion). Under
      // velocity Verlet the two are the same for particles that move only by their velocities.
      double rate;
      if (history && advance && touch[jj]) {
        rate = (overlap - slot[law_state]) / update->dt;
      } else {
        rate = -((v[i][0] - v[j][0]) * delx + (v[i][1] - v[j][1]) * dely +
                 (v[i][2] - v[j][2]) * delz) * rinv;
      }
      batch.i[n] = i;
      batch.j[n] = j;
      batch.delx[n] = delx;
      batch.dely[n] = dely;
      batch.delz[n] = delz;
      batch.rinv[n] = rinv;
      batch.overlap[n] = overlap;
      batch.rate[n] = rate;
      batch.radius_i[n] = frozen_i ? radj : radi;
      batch.radius_j[n] = frozen_i ? radi : radj;
      batch.mass_i[n] = frozen_i ? rmass[j] : rmass[i];
      batch.mass_j[n] = (frozen_i || frozen_j) ? INFINITY : rmass[j];
      if (history) {
        batch.slot[n] = slot;
        for (size_t k = 0; k < law_state; k++) batch.state[law_state * n + k] = slot[k];
      }
      n++;
      if (history && advance) touch[jj] = 1;
    }
  }

  if (n > 0) {
    int status = sinterdem_law_evaluate_batch(
        law, n, batch.overlap.data(), batch.rate.data(), batch.radius_i.data(),
        batch.radius_j.data(), batch.mass_i.data(), batch.mass_j.data(),
        history ? batch.state.data() : nullptr, law_state, batch.force.data(), nullptr);
    if (status != SINTERDEM_OK) {
      // The message names the contact's index in the batch: give the atoms too.
      std::string message = one_line(sinterdem_last_error());
      size_t c = 0;
      if (message.rfind("contact ", 0) == 0) c = std::strtoul(message.c_str() + 8, nullptr, 10);
      if (c >= n) c = 0;
      error->one(FLERR, "pair_style sinterdem: atoms {} and {} (overlap {:.6g} m): {}",
                 atom->tag[batch.i[c]], atom->tag[batch.j[c]], batch.overlap[c], message);
    }
  }
  for (size_t c = 0; c < n; c++) {
    apply(batch.i[c], batch.j[c], batch.force[c] * batch.rinv[c], batch.delx[c], batch.dely[c],
          batch.delz[c], nlocal, newton_pair);
    if (history && advance) {
      double *slot = batch.slot[c];
      const double *state = &batch.state[law_state * c];
      for (size_t k = 0; k < law_state; k++) slot[k] = state[k];
      slot[law_state] = batch.overlap[c];
      slot[law_state + 1] = batch.force[c];
    }
  }
}

// LAMMPS's convention: the force on i is fpair (x_i - x_j).
inline void PairSinterdem::apply(int i, int j, double fpair, double delx, double dely,
                                 double delz, int nlocal, int newton_pair)
{
  double **f = atom->f;
  f[i][0] += delx * fpair;
  f[i][1] += dely * fpair;
  f[i][2] += delz * fpair;
  if (newton_pair || j < nlocal) {
    f[j][0] -= delx * fpair;
    f[j][1] -= dely * fpair;
    f[j][2] -= delz * fpair;
  }
  if (evflag) ev_tally(i, j, nlocal, newton_pair, 0.0, 0.0, fpair, delx, dely, delz);
}

// Grows the arrays to hold `most` contacts (they never shrink: after the first steps a step
// allocates nothing).
void PairSinterdem::Batch::reserve(size_t most, size_t state_len)
{
  if (i.size() >= most && state.size() >= most * state_len) return;
  most += most / 4;
  for (auto *a : {&i, &j}) a->resize(most);
  for (auto *a : {&delx, &dely, &delz, &rinv, &overlap, &rate, &radius_i, &radius_j, &mass_i,
                  &mass_j, &force})
    a->resize(most);
  state.resize(most * state_len);
  slot.resize(most);
}

double PairSinterdem::single(int i, int j, int /*itype*/, int /*jtype*/, double rsq,
                             double /*factor_coul*/, double /*factor_lj*/, double &fforce)
{
  double *radius = atom->radius;
  const double radsum = radius[i] + radius[j];
  for (int m = 0; m < S_COUNT; m++) svector[m] = 0.0;
  fforce = 0.0;
  if (rsq >= radsum * radsum) return 0.0;

  double **x = atom->x;
  double **v = atom->v;
  const double delx = x[i][0] - x[j][0];
  const double dely = x[i][1] - x[j][1];
  const double delz = x[i][2] - x[j][2];
  const double r = sqrt(rsq);
  const double vnnr =
      (v[i][0] - v[j][0]) * delx + (v[i][1] - v[j][1]) * dely + (v[i][2] - v[j][2]) * delz;
  const bool frozen_i = atom->mask[i] & freeze_group_bit;
  const bool frozen_j = atom->mask[j] & freeze_group_bit;
  if (frozen_i && frozen_j) return 0.0;
  const double m1 = frozen_i ? atom->rmass[j] : atom->rmass[i];
  const double m2 = (frozen_i || frozen_j) ? INFINITY : atom->rmass[j];
  const double r1 = frozen_i ? radius[j] : radius[i], r2 = frozen_i ? radius[i] : radius[j];
  const double overlap = radsum - r;

  // p1 is the force the last compute() applied (kept in the history with the state). The
  // other parts come from a copy of the stored state (the state after that step) taken one
  // step further at the particles' velocities, the stored state left untouched: for a Maxwell
  // branch they are one step ahead of the force applied.
  std::vector<double> state(law_state > 0 ? law_state : 1, 0.0);
  double applied = NAN;
  if (history) {
    const int jnum = list->numneigh[i];
    int *jlist = list->firstneigh[i];
    double *states = fix_history->firstvalue[i];
    for (int jj = 0; jj < jnum; jj++) {
      neighprev++;
      if (neighprev >= jnum) neighprev = 0;
      if ((jlist[neighprev] & NEIGHMASK) == j) break;
    }
    const double *slot = &states[size_history * neighprev];
    for (size_t k = 0; k < law_state; k++) state[k] = slot[k];
    if (slot[law_state] == overlap) applied = slot[law_state + 1];
  }
  sinterdem_force out;
  int status = sinterdem_law_evaluate(law, overlap, -vnnr / r, r1, r2, m1, m2, state.data(),
                                      law_state, &out);
  if (status != SINTERDEM_OK)
    error->one(FLERR, "pair_style sinterdem: single(): {}", sinterdem_last_error());
  const double total = std::isnan(applied) ? out.total : applied;
  fforce = total / r;
  svector[S_FORCE] = total;
  svector[S_OVERLAP] = overlap;
  svector[S_NECK] = out.neck_radius;
  svector[S_VISCOUS] = out.viscous;
  svector[S_DRIVING] = out.driving;
  svector[S_DAMPING] = out.damping;
  svector[S_ELASTIC] = out.elastic;
  return 0.0;
}

/* ---------------------------------------------------------------------- */

void PairSinterdem::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) fwrite(&setflag[i][j], sizeof(int), 1, fp);
}

void PairSinterdem::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (comm->me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
    }
}

// The law's TOML text itself goes into the restart file: a restart needs no law file.
void PairSinterdem::write_restart_settings(FILE *fp)
{
  auto put = [fp](const std::string &s) {
    int n = static_cast<int>(s.size());
    fwrite(&n, sizeof(int), 1, fp);
    fwrite(s.data(), 1, n, fp);
  };
  put(law_text);
  put(law_source);
  put(temp_variable);
  fwrite(&temp_value, sizeof(double), 1, fp);
  // LAMMPS 2021 restart files do not keep the accumulated time (update->atime); the law's
  // time (blend ramp, temperature table) must carry on, so it travels here.
  double time = simulation_time();
  fwrite(&time, sizeof(double), 1, fp);
}

void PairSinterdem::read_restart_settings(FILE *fp)
{
  auto get = [this, fp](std::string &s) {
    int n = 0;
    if (comm->me == 0) utils::sfread(FLERR, &n, sizeof(int), 1, fp, nullptr, error);
    MPI_Bcast(&n, 1, MPI_INT, 0, world);
    s.resize(n);
    if (comm->me == 0 && n > 0) utils::sfread(FLERR, &s[0], 1, n, fp, nullptr, error);
    MPI_Bcast(&s[0], n, MPI_CHAR, 0, world);
  };
  get(law_text);
  get(law_source);
  get(temp_variable);
  double time = 0.0;
  if (comm->me == 0) {
    utils::sfread(FLERR, &temp_value, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &time, sizeof(double), 1, fp, nullptr, error);
  }
  MPI_Bcast(&temp_value, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&time, 1, MPI_DOUBLE, 0, world);
  // The header of the file (read before the pair style) set the step: the time now matches it.
  update->atime = time;
  update->atimestep = update->ntimestep;
  law_source += " (from the restart file)";
  build_law();
}

double PairSinterdem::memory_usage()
{
  // The batch arrays: 2 ints, 11 doubles and a pointer per contact, plus the states.
  const double per_contact = 2 * sizeof(int) + 11 * sizeof(double) + sizeof(double *);
  return per_contact * batch.i.size() + sizeof(double) * (batch.state.size() + S_COUNT);
}
