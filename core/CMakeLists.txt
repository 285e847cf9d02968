# core: the per-sample estimator: sample and truth types, state and tangent layouts, model
# (f, F, h, H, Q), the float EKF, rest detector, smoother and SPSC queue (docs/architecture.md).
# Depends on Eigen only: no OS, no I/O, no heap in the per-sample path.
add_library(jt_core
  src/model.cpp
  src/downdate.cpp
  src/ekf.cpp
  src/body_rest_detector.cpp
  src/rest_detector.cpp
  src/jump_detector.cpp
  src/history.cpp
  src/segmenter.cpp
  src/smoother.cpp
  src/result.cpp
)
# BUILD_INTERFACE / INSTALL_INTERFACE: the exported jumptrack::core (cmake/JumptrackInstall.cmake).
target_include_directories(jt_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(jt_core PUBLIC Eigen3::Eigen)
# Lets tests forbid heap use in the per-sample path (Eigen::internal::set_is_malloc_allowed).
target_compile_definitions(jt_core PUBLIC EIGEN_RUNTIME_NO_MALLOC)
# The rest decisions must not depend on the platform (issue 16): GCC contracts a*b+c into a fused
# multiply-add by default on aarch64 (the generic x86-64 build has none), which changes the rest
# statistic's last bits and so flips decisions at the threshold. Its file is built without.
set_source_files_properties(src/rest_detector.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
jt_set_warnings(jt_core)
