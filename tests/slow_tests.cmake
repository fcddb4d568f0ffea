# The tests labelled `slow`: each took 6 s or more in a full `ctest -j2` run on the 2-core machine
# (2026-12-22, beside other builds; 10 s is the `fast` label's bound, 6 s leaves room for a busy
# machine). Per executable, gtest filter patterns; every other test of the executable is `fast`.
# Regenerate from a run's times: `ctest -j2 --output-junit junit.xml`, then list the tests whose
# time is 6 s or more here.
set(SHELLSOUND_SLOW_test_backbone "Backbone.PlateShiftWithinTenPercentOfTheFullOrderAtDeflectionH")
set(SHELLSOUND_SLOW_test_nonlinear_default_basis
    "NonlinearDefaultBasis.HardHitFundamentalWithinHalfAPercentOfTheFullOrder"
    "NonlinearDefaultBasis.HardHitThroughManyDerivativesStaysStable")
set(SHELLSOUND_SLOW_test_nonlinear_shell "NonlinearShell.EnergyOverOneHundredThousandStepsExactAndCubature")
set(SHELLSOUND_SLOW_test_shell_modes
    "Thin/*" "Thick/*" "Meshes/*"            # the spheres, every mesh and thickness
    "ShellModes.DefaultCanConvergenceTable" "ShellModes.CircularPlateConvergesAtSecondOrder")
set(SHELLSOUND_SLOW_test_solid_modes
    "FreeBar.AxialAndTorsionWithinThreePercent" "FreeBar.QuadraticBendingWithinOnePointFivePercentOfTimoshenko"
    "FreeBar.QuadraticEigenvalueConvergesAtAboutFourthOrder" "FreeSolidSphere.T2AndS2MultipletsWithinTwoPercent")
set(SHELLSOUND_SLOW_test_transfer
    "TransferFiles.ChosenModesAreSolvedAloneAndTheOutputWaitsForTheRest"
    "TransferFiles.WritesMapsThatReadBackResumeFromTheSidecarAndSplitOverMpiRanks"
    "TransferGeneric.OscillatingSphereHighKaWithHalfWavelengthPml" "TransferGeneric.OscillatingSphereLowKa"
    "TransferOpenShell.*"
    "TransferShells.OrderSixSphereGetsTheTermsItsNearFieldNeeds" "TransferShells.OrderThreeExtraTerm"
    "TransferShells.PulsatingSphereStandard")
