// shellsound: the sound of struck objects from their shape and material.
//   shellsound demo -o out/demo
//   shellsound mesh can --radius 0.08 --height 0.2 --triangles 20000 -o can.obj
//   shellsound modes can.obj --material steel --thickness 5e-4 --modes 50 -o can.modes.h5
//   shellsound transfer can.modes.h5 -o can.ffat.h5
//   mpirun -np 2 shellsound transfer can.modes.h5 -o can.ffat.h5
//   shellsound info can.modes.h5
#include "common/mpi_session.h"
#include "cli/cli.h"

int main(int argc, char** argv) {
  shellsound::MpiSession mpi(&argc, &argv);
  return shellsound::run_cli(argc, argv);
}
