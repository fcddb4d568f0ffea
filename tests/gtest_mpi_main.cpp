// GoogleTest main for every test executable: MPI is started once, as in shellsound's main,
// because ZMUMPS (the OpenMPI build) needs it.
#include <gtest/gtest.h>

#include "common/mpi_session.h"

int main(int argc, char** argv) {
  shellsound::MpiSession mpi(&argc, &argv);
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
