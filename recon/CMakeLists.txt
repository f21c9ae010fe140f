nlos_module(nlos_recon nlos_core TBB::tbb)
if(NLOS_NATIVE)
  target_compile_options(nlos_recon PRIVATE -O3 -march=native)
endif()
