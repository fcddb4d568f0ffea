// GoogleTest main for every test executable: MPI as in shellsound's main (started at once under
// mpirun, else by the first stage that needs it: ZMUMPS, deal.II).
#include <gtest/gtest.h>

#include "common/mpi_session.h"

int main(int argc, char** argv) {
  shellsound::MpiSession mpi(&argc, &argv);
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
