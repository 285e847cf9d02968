# host_sim tests: motions (kinematic consistency, cube and jump specification), the IMU error
# model, the simulate() API, and the simulation through an emulated chip (issue 7). See cmake/JumptrackTesting.cmake.
jt_add_cpputest(NAME jt_host_sim_tests
  SOURCES
    test_random.cpp
    test_trajectory.cpp
    test_motions.cpp
    test_imu_model.cpp
    test_simulator.cpp
    test_statistics_long.cpp
    test_emulated_chip.cpp
  LIBS jt_host_sim
  GROUPS SimRandom SimTrajectory SimCube SimJump SimStatic
         SimErrorModel
         SimSampling SimApi SimDeterminism SimThroughChip
  LONG_GROUPS SimStatisticsLong
  # finite differences of the double-precision kinematics: 1 s here, 38 s under qemu; the jump's
  # realism and the leg mounts' kinematics (sway, wobble, impacts; physics of the double-precision
  # simulator, not the board's arithmetic): 1 s here, 37 s under qemu (issue 18, CI time)
  NOT_EMULATED_GROUPS SimKinematics SimJumpRealism SimJumpLeg
)
