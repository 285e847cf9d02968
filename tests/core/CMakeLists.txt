find_package(Threads REQUIRED)
jt_add_cpputest(NAME jt_core_tests
  SOURCES test_jacobians.cpp test_ekf.cpp test_smoother.cpp test_rest_detector.cpp test_original_derivation.cpp
          test_body_rest_detector.cpp test_motion_aiding.cpp
          test_spsc_queue.cpp test_history.cpp test_segmenter.cpp test_jump_detector.cpp test_downdate.cpp
  LIBS jt_core jt_analysis jt_host_sim Threads::Threads
  GROUPS Jacobians SeedCorrections EkfVsReference EkfSafeguards EkfAlignment Smoother RestDetector OriginalDerivation
         BodyRestDetector MotionAiding
         SpscQueue History Segmenter JumpDetector Downdate
  LONG_GROUPS EkfLong)
# COST: seconds under qemu-aarch64 (tests/cli/CMakeLists.txt).
set_tests_properties(jt_core_tests.Smoother PROPERTIES COST 87)
set_tests_properties(jt_core_tests.EkfVsReference PROPERTIES COST 53)
# Calibration: needs the simulator for its ground truth.
jt_add_cpputest(NAME jt_calibration_tests
  SOURCES test_calibration.cpp
  LIBS jt_analysis jt_host_sim
  GROUPS Calibration CalibrationRealData)
# Allan deviation: synthetic series and the simulator's static runs.
jt_add_cpputest(NAME jt_allan_tests
  SOURCES test_allan.cpp
  LIBS jt_analysis jt_host_sim
  GROUPS Allan AllanSim)
# The one result type (jt::Status / jt::Result) and its message format.
jt_add_cpputest(NAME jt_result_tests
  SOURCES test_result.cpp
  LIBS jt_core
  GROUPS Result)
