nlos_module(nlos_recon nlos_core TBB::tbb)
# Two rooms beside what they share: the RSD engine (rsd/) and the baselines (baselines/).
file(GLOB room_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rsd/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/baselines/*.cpp)
target_sources(nlos_recon PRIVATE ${room_srcs})
# -O3: the spectral engine's loops (recon/fast_math.h) are written to be vectorised. No trapping
# math and no errno from sqrt: neither changes a result (no fast-math), both let GCC if-convert and
# vectorise loops with divisions and square roots. Limited-range complex arithmetic: std::complex's
# * and / compute the textbook formulas inline instead of calling __muldc3 / __divdc3, which differ
# only when a result would be NaN (our data are checked finite); measured 0.52 -> see README.
target_compile_options(nlos_recon PRIVATE -O3 -fno-trapping-math -fno-math-errno -fcx-limited-range)
if(NLOS_NATIVE)
  target_compile_options(nlos_recon PRIVATE -O3 -march=native)
endif()
# The band limit's decisions must round identically in vector and scalar code (recon/rsd/rsd_terms.cpp).
set_source_files_properties(rsd/rsd_terms.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
