// lmp_sinterdem: LAMMPS as Debian ships it (liblammps, no plugin loader), with the pair style
// `sinterdem` added to the style table before the input runs. The command line is lmp's
// (-in, -var, -log, -screen, ...): LAMMPS parses it in its constructor.

#include "force.h"
#include "input.h"
#include "lammps.h"
#include "pair_sinterdem.h"

#include <mpi.h>

using namespace LAMMPS_NS;

static Pair *create_sinterdem(LAMMPS *lmp) { return new PairSinterdem(lmp); }

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  auto *lmp = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  // The constructor only opens the input; commands (pair_style among them) run in file(),
  // so the style is known to every command of the deck.
  (*lmp->force->pair_map)["sinterdem"] = &create_sinterdem;
  lmp->input->file();
  delete lmp;
  MPI_Barrier(MPI_COMM_WORLD);
  MPI_Finalize();
  return 0;
}
